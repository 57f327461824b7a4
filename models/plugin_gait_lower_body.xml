<?xml version="1.0" encoding="UTF-8"?>
<!--
  Plug-in Gait lower body (Vicon), reproduced from its own output frames, so
  a Vicon pipeline can be checked against an independent computation. It
  reads the segment "bones" Plug-in Gait writes as virtual markers into the
  C3D file (Vicon Nexus documentation, "Plug-in Gait bones" and "Plug-in Gait
  kinematic variables"): for each segment an origin O and three points along
  its axes, A (anterior, +X), L (+Y: to the subject's left on both sides,
  "lateral" in Vicon's list) and P (proximal, +Z):
    pelvis        PELO PELA PELL PELP
    femur (R, L)  RFEO RFEA RFEL RFEP, LFEO LFEA LFEL LFEP
    tibia (R, L)  RTIO RTIA RTIL RTIP, LTIO LTIA LTIL LTIP
  No static trial and no calibration: each frame is built from its own
  points (TrackedAnatomicalFrame), Z exactly from O to P, X from O to A made
  perpendicular to Z, Y completing the right-handed frame (O to L on
  Plug-in Gait's orthonormal frames; its virtual markers are stored as
  32-bit floats, so expect agreement to about 1e-4 deg, not to rounding).

  Plug-in Gait's segment axes are the same on both sides: X anterior, Y to
  the subject's LEFT, Z proximal (so Y is medial on the right leg and
  lateral on the left). Angles are its Y-X-Z Cardan sequence, body-fixed,
  R = Ry(q1) Rx(q2) Rz(q3), of the distal segment in the proximal one:
  q1 about Y (flexion), q2 about the floating X' (ab/adduction), q3 about
  Z'' (rotation). Positive q1 tilts the distal segment's +Z forward, which is
  hip extension but knee flexion; so, matching Vicon's table of "lower body
  angles as output from Plug-in Gait":
    right hip:  flexion = -q1, adduction = +q2, internal rotation = +q3
    right knee: flexion = +q1, varus (adduction) = +q2, internal rotation = +q3
    left hip:   flexion = -q1, adduction = -q2, internal rotation = -q3
    left knee:  flexion = +q1, varus (adduction) = -q2, internal rotation = -q3
  The left side negates ab/adduction (varus/valgus) and rotation: with Y to
  the left on both legs, the same rotation moves a left limb the mirrored way.

  Not here: the ankle (Plug-in Gait takes it from the torsioned tibia and a
  foot frame of its own, Y-Z-X with a 90 degree flexion offset), the pelvis
  and foot progression angles (relative to the trial's progression frame).
  Plug-in Gait computes the knee from the untorsioned tibia: check that the
  tibia bones of a file are that frame (with the default tibial torsion of 0
  both coincide).
  Tested by construction, and on a real Vicon trial with Plug-in Gait's own
  outputs (tests/data/vicon/FunctionalStatic.c3d): its RHipAngles, LHipAngles,
  RKneeAngles and LKneeAngles are reproduced to 2.5e-5 deg in every frame
  (tests/model_language_test.cpp, ShippedModels).
-->
<JointkinModel name="plugin_gait_lower_body" format_version="1">
  <Description>Vicon Plug-in Gait hips and knees from its own segment output (O/A/L/P virtual markers), no static trial; Y-X-Z Cardan angles with Plug-in Gait's signs.</Description>

  <Segment name="pelvis">
    <TrackedAnatomicalFrame origin="PELO">
      <PrimaryAxis axis="z" from="PELO" to="PELP"/>
      <SecondaryAxis axis="x" from="PELO" to="PELA"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Segment name="right_femur">
    <TrackedAnatomicalFrame origin="RFEO">
      <PrimaryAxis axis="z" from="RFEO" to="RFEP"/>
      <SecondaryAxis axis="x" from="RFEO" to="RFEA"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Segment name="right_tibia">
    <TrackedAnatomicalFrame origin="RTIO">
      <PrimaryAxis axis="z" from="RTIO" to="RTIP"/>
      <SecondaryAxis axis="x" from="RTIO" to="RTIA"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Segment name="left_femur">
    <TrackedAnatomicalFrame origin="LFEO">
      <PrimaryAxis axis="z" from="LFEO" to="LFEP"/>
      <SecondaryAxis axis="x" from="LFEO" to="LFEA"/>
    </TrackedAnatomicalFrame>
  </Segment>
  <Segment name="left_tibia">
    <TrackedAnatomicalFrame origin="LTIO">
      <PrimaryAxis axis="z" from="LTIO" to="LTIP"/>
      <SecondaryAxis axis="x" from="LTIO" to="LTIA"/>
    </TrackedAnatomicalFrame>
  </Segment>

  <Joint name="right_hip" proximal="pelvis" distal="right_femur" side="right">
    <AngleSet name="pig" sequence="YXZ" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="y" name="flexion" sign="-1" positive="hip flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="1" positive="thigh adducted"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="1" positive="thigh internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="right_knee" proximal="right_femur" distal="right_tibia" side="right">
    <AngleSet name="pig" sequence="YXZ" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="y" name="flexion" sign="1" positive="knee flexed"/>
      <Angle rotation="2" axis="x" name="varus" sign="1" positive="varus (shank adducted)"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="1" positive="shank internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="left_hip" proximal="pelvis" distal="left_femur" side="left">
    <AngleSet name="pig" sequence="YXZ" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="y" name="flexion" sign="-1" positive="hip flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="-1" positive="thigh adducted"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="-1" positive="thigh internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="left_knee" proximal="left_femur" distal="left_tibia" side="left">
    <AngleSet name="pig" sequence="YXZ" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="y" name="flexion" sign="1" positive="knee flexed"/>
      <Angle rotation="2" axis="x" name="varus" sign="-1" positive="varus (shank adducted)"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="-1" positive="shank internally rotated"/>
    </AngleSet>
  </Joint>
</JointkinModel>
