<?xml version="1.0" encoding="UTF-8"?>
<!-- A batch over the five bundled example subjects (examples/batch/s01..s05: the
     synthetic jump with different anatomies, made by scripts/make_example_trial.py
     with --anatomy-seed 1..5):
       jointkin run config/example_batch.xml --jobs 2
     Subjects are found by the pattern; paths are relative to this file. -->
<JointkinSetup format_version="1">
  <JointkinModel file="../models/knee_right.xml"/>
  <Input lab_axes="z-up"/>
  <Output path="../build/example_batch.h5" angle_units="deg"/>
  <SubjectPattern static="../examples/batch/{subject}/static_trial.mat"
                  trials="../examples/batch/{subject}/{trial}_dynamic.mat"/>
</JointkinSetup>
