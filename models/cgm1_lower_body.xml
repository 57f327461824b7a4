<?xml version="1.0" encoding="UTF-8"?>
<!--
  The Conventional Gait Model, lower body (CGM1; Vicon's Plug-in Gait), both
  sides, from the Plug-in Gait markers and the subject's parameters. Written
  from the published method (Davis, Ounpuu, Tyburski & Gage 1991, Hum Mov Sci
  10:575-587; Kadaba, Ramakrishnan & Wootten 1990, J Orthop Res 8:383-392;
  Baker, Leboeuf, Reay & Sangeux 2018, the conventional gait model; Vicon's
  Plug-in Gait reference guide for axes, sequences and signs). docs/cgm.md
  gives every construction and the comparison with Vicon's own output.

  Markers: RASI LASI RPSI LPSI (or SACR: sacrum="SACR" on every rule), and per
  side THI KNE TIB ANK TOE, plus HEE in the static trial.
  Parameters (static trial, C3D PROCESSING group, names as Plug-in Gait writes
  them; each rule attribute may name another parameter or give a number in mm):
  RLegLength LLegLength InterAsisDistance R/LAsisTrocanterDistance
  "Marker Diameter" R/LKneeWidth R/LAnkleWidth R/LTibialTorsion
  "Right/Left Foot Flat". Without InterAsisDistance the ASIS markers' distance
  is used, without AsisTrocanterDistance 0.1288 leg length - 48.56 mm, without
  tibial torsion 0, without foot flat 0.

  Each segment is rebuilt in every frame from markers (the CGM uses no
  clusters): the Cgm*Frame rule is the Plug-in Gait segment itself, and the
  anatomical frame is declared equal to it (origin, Z and Y from OffsetPoints
  of the rule's own frame), so X_LcsAcs is the identity. The OffsetPoints
  named PELO, RHJC, RKJC, RAJC (and the left ones) are the segment origins:
  the hip-centre midpoint, the Davis hip centres, the chord knee and ankle
  centres, written per frame under landmarks/.

  Axes on every segment and both sides (Plug-in Gait): X anterior, Y to the
  subject's LEFT, Z proximal; the foot: Z from the toe towards the heel, X up.
  - pelvis: Y from RASI to LASI; X in the plane of the ASIS and the PSIS
    midpoint, anterior; origin between the hip centres (Plug-in Gait's PELO).
  - femur: origin at the hip centre (Davis regression in the pelvis); Z from
    the knee centre (chord: THI, hip centre, KNE, knee width / 2 + marker
    radius) to the hip centre; Y through KNE, orthogonalised.
  - tibia (knee): origin at the knee centre; Z from the ankle centre (chord:
    TIB, knee centre, ANK, ankle width / 2 + marker radius) to the knee
    centre; Y through ANK, orthogonalised.
  - tibia_torsioned (ankle): the same turned about Z by the tibial torsion.
  - foot: origin at the ankle centre; Z from TOE to the ankle centre, Y the
    torsioned tibia's, then turned by the static offsets (Plug-in Gait's
    StaticPlantFlex and StaticRotOff): the YXZ angles q1, q2 of the heel-toe
    foot (Z from TOE to HEE, levelled when the foot is flat) in that foot on
    the static trial, fixed for every trial; the third angle is dropped as
    Plug-in Gait drops it (offsets="static_full" keeps it).

  Angles: the distal frame in the proximal one, body-fixed Cardan angles
  (Plug-in Gait): hip and knee Y-X-Z, R = Ry(q1) Rx(q2) Rz(q3); the ankle
  Y-Z-X, R = Ry(q1) Rz(q2) Rx(q3). Signs as Plug-in Gait reports them
  (right side; the left takes sign -1 on the second and third angles):
  - hip: flexion = -q1, adduction = +q2, internal rotation = +q3.
  - knee: flexion = +q1, varus = +q2, internal rotation = +q3.
  - ankle: dorsiflexion = -q1 - 90 deg (the foot's Z lies along the foot),
    inversion = -q2 (q2 about the foot's long axis), internal rotation = +q3
    (q3 about the foot's upward X).
-->
<JointkinModel name="cgm1_lower_body" format_version="1">
  <Description>The Conventional Gait Model (Plug-in Gait lower body), both sides: pelvis, femurs, tibiae and feet from the Plug-in Gait markers and the subject parameters of the static trial (Davis et al. 1991; Kadaba et al. 1990).</Description>

  <Landmarks>
    <OffsetPoint name="PELO" segment="pelvis" offset_m="0 0 0"/>
    <OffsetPoint name="pelvis_y" segment="pelvis" offset_m="0 0.1 0"/>
    <OffsetPoint name="pelvis_z" segment="pelvis" offset_m="0 0 0.1"/>
    <OffsetPoint name="RHJC" segment="femur_r" offset_m="0 0 0"/>
    <OffsetPoint name="femur_r_y" segment="femur_r" offset_m="0 0.1 0"/>
    <OffsetPoint name="femur_r_z" segment="femur_r" offset_m="0 0 0.1"/>
    <OffsetPoint name="RKJC" segment="tibia_r" offset_m="0 0 0"/>
    <OffsetPoint name="tibia_r_y" segment="tibia_r" offset_m="0 0.1 0"/>
    <OffsetPoint name="tibia_r_z" segment="tibia_r" offset_m="0 0 0.1"/>
    <OffsetPoint name="RAJC" segment="tibia_torsioned_r" offset_m="0 0 0"/>
    <OffsetPoint name="tibia_torsioned_r_y" segment="tibia_torsioned_r" offset_m="0 0.1 0"/>
    <OffsetPoint name="tibia_torsioned_r_z" segment="tibia_torsioned_r" offset_m="0 0 0.1"/>
    <OffsetPoint name="foot_r_o" segment="foot_r" offset_m="0 0 0"/>
    <OffsetPoint name="foot_r_y" segment="foot_r" offset_m="0 0.1 0"/>
    <OffsetPoint name="foot_r_z" segment="foot_r" offset_m="0 0 0.1"/>
    <OffsetPoint name="LHJC" segment="femur_l" offset_m="0 0 0"/>
    <OffsetPoint name="femur_l_y" segment="femur_l" offset_m="0 0.1 0"/>
    <OffsetPoint name="femur_l_z" segment="femur_l" offset_m="0 0 0.1"/>
    <OffsetPoint name="LKJC" segment="tibia_l" offset_m="0 0 0"/>
    <OffsetPoint name="tibia_l_y" segment="tibia_l" offset_m="0 0.1 0"/>
    <OffsetPoint name="tibia_l_z" segment="tibia_l" offset_m="0 0 0.1"/>
    <OffsetPoint name="LAJC" segment="tibia_torsioned_l" offset_m="0 0 0"/>
    <OffsetPoint name="tibia_torsioned_l_y" segment="tibia_torsioned_l" offset_m="0 0.1 0"/>
    <OffsetPoint name="tibia_torsioned_l_z" segment="tibia_torsioned_l" offset_m="0 0 0.1"/>
    <OffsetPoint name="foot_l_o" segment="foot_l" offset_m="0 0 0"/>
    <OffsetPoint name="foot_l_y" segment="foot_l" offset_m="0 0.1 0"/>
    <OffsetPoint name="foot_l_z" segment="foot_l" offset_m="0 0 0.1"/>
  </Landmarks>

  <Segment name="pelvis">
    <TechnicalFrame>
      <CgmPelvisFrame origin="hip_midpoint"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="PELO">
      <PrimaryAxis axis="z" from="PELO" to="pelvis_z"/>
      <SecondaryAxis axis="y" from="PELO" to="pelvis_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="femur_r">
    <TechnicalFrame>
      <CgmFemurFrame side="right" origin="hip"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RHJC">
      <PrimaryAxis axis="z" from="RHJC" to="femur_r_z"/>
      <SecondaryAxis axis="y" from="RHJC" to="femur_r_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="tibia_r">
    <TechnicalFrame>
      <CgmTibiaFrame side="right" origin="knee"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RKJC">
      <PrimaryAxis axis="z" from="RKJC" to="tibia_r_z"/>
      <SecondaryAxis axis="y" from="RKJC" to="tibia_r_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="tibia_torsioned_r">
    <TechnicalFrame>
      <CgmTibiaFrame side="right" origin="ankle" torsion="applied"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RAJC">
      <PrimaryAxis axis="z" from="RAJC" to="tibia_torsioned_r_z"/>
      <SecondaryAxis axis="y" from="RAJC" to="tibia_torsioned_r_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="foot_r">
    <TechnicalFrame>
      <CgmFootFrame side="right" offsets="static"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="foot_r_o">
      <PrimaryAxis axis="z" from="foot_r_o" to="foot_r_z"/>
      <SecondaryAxis axis="y" from="foot_r_o" to="foot_r_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="femur_l">
    <TechnicalFrame>
      <CgmFemurFrame side="left" origin="hip"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LHJC">
      <PrimaryAxis axis="z" from="LHJC" to="femur_l_z"/>
      <SecondaryAxis axis="y" from="LHJC" to="femur_l_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="tibia_l">
    <TechnicalFrame>
      <CgmTibiaFrame side="left" origin="knee"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LKJC">
      <PrimaryAxis axis="z" from="LKJC" to="tibia_l_z"/>
      <SecondaryAxis axis="y" from="LKJC" to="tibia_l_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="tibia_torsioned_l">
    <TechnicalFrame>
      <CgmTibiaFrame side="left" origin="ankle" torsion="applied"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LAJC">
      <PrimaryAxis axis="z" from="LAJC" to="tibia_torsioned_l_z"/>
      <SecondaryAxis axis="y" from="LAJC" to="tibia_torsioned_l_y"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="foot_l">
    <TechnicalFrame>
      <CgmFootFrame side="left" offsets="static"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="foot_l_o">
      <PrimaryAxis axis="z" from="foot_l_o" to="foot_l_z"/>
      <SecondaryAxis axis="y" from="foot_l_o" to="foot_l_y"/>
    </AnatomicalFrame>
  </Segment>

  <Joint name="hip_r" proximal="pelvis" distal="femur_r" side="right">
    <AngleSet name="plugin_gait" sequence="YXZ">
      <Angle rotation="1" axis="y" name="flexion" sign="-1" positive="hip flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="1" positive="thigh towards the midline"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="1" positive="thigh turned inwards"/>
    </AngleSet>
  </Joint>
  <Joint name="knee_r" proximal="femur_r" distal="tibia_r" side="right">
    <AngleSet name="plugin_gait" sequence="YXZ">
      <Angle rotation="1" axis="y" name="flexion" sign="1" positive="knee flexed"/>
      <Angle rotation="2" axis="x" name="varus" sign="1" positive="shank towards the midline (varus)"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="1" positive="shank turned inwards"/>
    </AngleSet>
  </Joint>
  <Joint name="ankle_r" proximal="tibia_torsioned_r" distal="foot_r" side="right">
    <AngleSet name="plugin_gait" sequence="YZX">
      <Angle rotation="1" axis="y" name="dorsiflexion" sign="-1" offset_deg="-90" positive="toes up"/>
      <Angle rotation="2" axis="z" name="inversion" sign="-1" positive="sole turned towards the midline"/>
      <Angle rotation="3" axis="x" name="internal_rotation" sign="1" positive="toes turned inwards"/>
    </AngleSet>
  </Joint>

  <Joint name="hip_l" proximal="pelvis" distal="femur_l" side="left">
    <AngleSet name="plugin_gait" sequence="YXZ">
      <Angle rotation="1" axis="y" name="flexion" sign="-1" positive="hip flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="-1" positive="thigh towards the midline"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="-1" positive="thigh turned inwards"/>
    </AngleSet>
  </Joint>
  <Joint name="knee_l" proximal="femur_l" distal="tibia_l" side="left">
    <AngleSet name="plugin_gait" sequence="YXZ">
      <Angle rotation="1" axis="y" name="flexion" sign="1" positive="knee flexed"/>
      <Angle rotation="2" axis="x" name="varus" sign="-1" positive="shank towards the midline (varus)"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="-1" positive="shank turned inwards"/>
    </AngleSet>
  </Joint>
  <Joint name="ankle_l" proximal="tibia_torsioned_l" distal="foot_l" side="left">
    <AngleSet name="plugin_gait" sequence="YZX">
      <Angle rotation="1" axis="y" name="dorsiflexion" sign="-1" offset_deg="-90" positive="toes up"/>
      <Angle rotation="2" axis="z" name="inversion" sign="1" positive="sole turned towards the midline"/>
      <Angle rotation="3" axis="x" name="internal_rotation" sign="-1" positive="toes turned inwards"/>
    </AngleSet>
  </Joint>
</JointkinModel>
