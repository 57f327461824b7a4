<?xml version="1.0" encoding="UTF-8"?>
<!-- A batch over the six bundled example subjects (examples/batch/s01..s06: the
     synthetic jump with different anatomies, made by scripts/reference/make_example_trial.py
     with --anatomy-seed 1..6; s06 is a left leg, made with --side left):
       jointkin run config/example_batch.xml --jobs 2
     Subjects are found by the pattern; paths are relative to this file. A listed
     <Subject> replaces the found one of the same id: here s06, whose side="left"
     gives it the <SideModel> for left legs. -->
<JointkinSetup format_version="1">
  <JointkinModel file="../models/knee_right.xml"/>
  <SideModel side="left">
    <JointkinModel file="../models/knee_left.xml"/>
  </SideModel>
  <Input lab_axes="z-up"/>
  <Output path="../build/example_batch.h5" angle_units="deg"/>
  <SubjectPattern static="../examples/batch/{subject}/static_trial.mat"
                  trials="../examples/batch/{subject}/{trial}_dynamic.mat"/>
  <Subject id="s06" side="left">
    <Static path="../examples/batch/s06/static_trial.mat"/>
    <Trial path="../examples/batch/s06/jump_dynamic.mat"/>
  </Subject>
</JointkinSetup>
