<?xml version="1.0" encoding="UTF-8"?>
<!-- The bundled example as a setup document: jointkin run config/example_setup.xml
     Paths are relative to this file. -->
<JointkinSetup format_version="1">
  <JointkinModel file="../models/knee_right.xml"/>
  <Input lab_axes="z-up"/>
  <Output path="../build/example_setup.h5" angle_units="deg"/>
  <Subject id="subject01">
    <Static path="../examples/static_trial.mat"/>
    <Trial path="../examples/jump_dynamic.mat" name="jump"/>
  </Subject>
</JointkinSetup>
