<?xml version="1.0" encoding="UTF-8"?>
<!--
  Both lower limbs: pelvis, thighs, shanks and feet, with hips, knees and
  ankles, for a common clinical marker set with technical clusters (CAST,
  Cappozzo et al. 1995, Clin Biomech 10:171-178: clusters track the segments,
  anatomical landmarks are located once, in the static trial).

  Markers (right side; the left side is the same with L for R):
    pelvis  RASI LASI RPSI LPSI   anterior / posterior superior iliac spines
    thigh   RTH1 RTH2 RTH3 RTH4   cluster (rigid plate or wand markers)
    shank   RSH1 RSH2 RSH3 RSH4   cluster
    knee    RKNE RKNM             lateral / medial femoral epicondyle (static trial only)
    ankle   RANK RANM             lateral / medial malleolus (static trial only)
    foot    RHEE RTOE RMT5        posterior calcaneus, second metatarsal head,
                                  fifth metatarsal head; the foot's own cluster
  Dynamic trials need the pelvis, cluster and foot markers; the static trial
  needs them all. Any one marker of a four-marker cluster may be missing in a
  frame (ClusterFitFrame, least squares, Soderkvist & Wedin 1993, J Biomech
  26:1473-1477); each frame's fit residual is reported.

  Axes (ISB, Wu et al. 2002, J Biomech 35:543-548), the same on every segment
  and on both sides: X anterior, Y superior (along the long axis, proximal),
  Z to the subject's RIGHT. On the left side Z is medial, so the frames stay
  right-handed and a mirrored left limb has the right limb's clinical angles
  (see "Left side" below).
  - pelvis: origin at the ASIS midpoint; Z from LASI to RASI; X in the plane
    of both ASIS and the PSIS midpoint, orthogonal to Z, anterior (ISB).
  - hip joint centres: Harrington et al. 2007 (J Biomech 40:595-602)
    regression in that pelvis frame, carried by the pelvis cluster into every
    dynamic frame.
  - thigh (ISB femur): origin at the hip centre; Y from the knee centre (mid
    epicondyles) to the hip centre; Z along the epicondyles, orthogonalised.
  - shank (knee): origin at the knee centre; Y from the ankle centre (mid
    malleoli) to the knee centre; Z along the femoral epicondyles, as Grood &
    Suntay's tibial frame (1983, J Biomech Eng 105:136-144), so the flexion
    axes coincide in the static posture and tibial torsion does not show as
    knee rotation.
  - shank_malleolar (ankle; ISB tibia/fibula): the same cluster, origin at the
    ankle centre, Z exactly along the malleoli, Y towards the knee centre,
    orthogonalised. Tibial torsion lives between the two shank frames (Vicon's
    Plug-in Gait makes the same split with its "torsioned tibia").
  - foot: origin at the ankle centre; X from the heel to the toe marker; Y
    normal to the plane of the three foot markers (cross product), upward; Z
    completes. Heel and toe markers placed at the same height above the sole
    make the static foot flat (zero ankle inversion); otherwise set offsets.

  Angles: joint coordinate systems as the ISB recommends for hip and ankle
  (Wu et al. 2002) and Grood & Suntay for the knee: the distal Acs in the
  proximal Acs, body-fixed Z-X-Y, R = Rz(q1) Rx(q2) Ry(q3): q1 about the
  proximal Z (flexion axis), q2 about the floating axis, q3 about the distal
  long axis Y. Right side, positive values:
  - hip: flexion = +q1, adduction = +q2, internal rotation = +q3.
  - knee: flexion = -q1 (a positive q1 swings the shank forward: extension),
    adduction (varus) = +q2, internal rotation = +q3.
  - ankle: dorsiflexion = +q1, inversion = +q2, internal rotation (foot
    adduction) = +q3.

  Left side. Mirroring the lab through the sagittal plane, M = diag(-1, 1, 1),
  and exchanging R and L maps a right limb onto a left one. The left
  constructions are the mirrored ones with the medio-lateral directions
  reversed so Z still points right: Z from LKNE to LKNM (lateral to medial),
  from LANK to LANM, and the foot normal as (TOE - HEE) x (MT5 - HEE) instead
  of (MT5 - HEE) x (TOE - HEE). Then every left Acs is R_left = M R_right D
  with D = diag(1, 1, -1), each joint rotation R_left = D R_right D =
  Rz(q1) Rx(-q2) Ry(-q3): the left q2 and q3 take sign -1, q1 keeps its sign.
  Tested: a mirrored body gives the left joints the right joints' angles.
-->
<JointkinModel name="lower_limb_bilateral" format_version="1">
  <Description>Pelvis, thighs, shanks and feet of both sides; hips, knees and ankles with ISB axes and joint coordinate systems (Wu et al. 2002; Grood and Suntay 1983).</Description>

  <Landmarks>
    <Midpoint name="MID_ASIS" points="RASI LASI"/>
    <Midpoint name="MID_PSIS" points="RPSI LPSI"/>
    <HipJointCentre name="RHJC" method="harrington" side="right" asis_right="RASI" asis_left="LASI" psis_right="RPSI" psis_left="LPSI" segment="pelvis"/>
    <HipJointCentre name="LHJC" method="harrington" side="left" asis_right="RASI" asis_left="LASI" psis_right="RPSI" psis_left="LPSI" segment="pelvis"/>
    <Midpoint name="RKJC" points="RKNE RKNM" segment="right_thigh"/>
    <Midpoint name="LKJC" points="LKNE LKNM" segment="left_thigh"/>
    <Midpoint name="RAJC" points="RANK RANM" segment="right_shank"/>
    <Midpoint name="LAJC" points="LANK LANM" segment="left_shank"/>
  </Landmarks>

  <Segment name="pelvis">
    <TechnicalFrame>
      <ClusterFitFrame markers="RASI LASI RPSI LPSI" origin="RASI" axis="LASI" plane="RPSI"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="MID_ASIS">
      <PrimaryAxis axis="z" from="LASI" to="RASI"/>
      <SecondaryAxis axis="x" from="MID_PSIS" to="MID_ASIS"/>
    </AnatomicalFrame>
  </Segment>

  <!-- Right limb -->
  <Segment name="right_thigh">
    <TechnicalFrame>
      <ClusterFitFrame markers="RTH1 RTH2 RTH3 RTH4" origin="RTH1" axis="RTH2" plane="RTH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RHJC">
      <PrimaryAxis axis="y" from="RKJC" to="RHJC"/>
      <SecondaryAxis axis="z" from="RKNM" to="RKNE"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="right_shank">
    <TechnicalFrame>
      <ClusterFitFrame markers="RSH1 RSH2 RSH3 RSH4" origin="RSH1" axis="RSH2" plane="RSH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RKJC">
      <PrimaryAxis axis="y" from="RAJC" to="RKJC"/>
      <SecondaryAxis axis="z" from="RKNM" to="RKNE"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="right_shank_malleolar">
    <TechnicalFrame>
      <ClusterFitFrame markers="RSH1 RSH2 RSH3 RSH4" origin="RSH1" axis="RSH2" plane="RSH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RAJC">
      <PrimaryAxis axis="z" from="RANM" to="RANK"/>
      <SecondaryAxis axis="y" from="RAJC" to="RKJC"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="right_foot">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="RHEE" x_axis="RTOE" xz_plane="RMT5"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RAJC">
      <PrimaryAxis axis="x" from="RHEE" to="RTOE"/>
      <SecondaryCrossAxis axis="y" first_from="RHEE" first_to="RMT5" second_from="RHEE" second_to="RTOE"/>
    </AnatomicalFrame>
  </Segment>

  <!-- Left limb: the mirror image, medio-lateral directions reversed (see above) -->
  <Segment name="left_thigh">
    <TechnicalFrame>
      <ClusterFitFrame markers="LTH1 LTH2 LTH3 LTH4" origin="LTH1" axis="LTH2" plane="LTH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LHJC">
      <PrimaryAxis axis="y" from="LKJC" to="LHJC"/>
      <SecondaryAxis axis="z" from="LKNE" to="LKNM"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="left_shank">
    <TechnicalFrame>
      <ClusterFitFrame markers="LSH1 LSH2 LSH3 LSH4" origin="LSH1" axis="LSH2" plane="LSH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LKJC">
      <PrimaryAxis axis="y" from="LAJC" to="LKJC"/>
      <SecondaryAxis axis="z" from="LKNE" to="LKNM"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="left_shank_malleolar">
    <TechnicalFrame>
      <ClusterFitFrame markers="LSH1 LSH2 LSH3 LSH4" origin="LSH1" axis="LSH2" plane="LSH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LAJC">
      <PrimaryAxis axis="z" from="LANK" to="LANM"/>
      <SecondaryAxis axis="y" from="LAJC" to="LKJC"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="left_foot">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="LHEE" x_axis="LTOE" xz_plane="LMT5"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LAJC">
      <PrimaryAxis axis="x" from="LHEE" to="LTOE"/>
      <SecondaryCrossAxis axis="y" first_from="LHEE" first_to="LTOE" second_from="LHEE" second_to="LMT5"/>
    </AnatomicalFrame>
  </Segment>

  <Joint name="right_hip" proximal="pelvis" distal="right_thigh" side="right">
    <AngleSet name="isb" sequence="ZXY" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="z" name="flexion" sign="1" positive="hip flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="1" positive="thigh adducted"/>
      <Angle rotation="3" axis="y" name="internal_rotation" sign="1" positive="thigh internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="right_knee" proximal="right_thigh" distal="right_shank" side="right">
    <AngleSet name="isb" sequence="ZXY" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="z" name="flexion" sign="-1" positive="knee flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="1" positive="varus (shank adducted)"/>
      <Angle rotation="3" axis="y" name="internal_rotation" sign="1" positive="shank internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="right_ankle" proximal="right_shank_malleolar" distal="right_foot" side="right">
    <AngleSet name="isb" sequence="ZXY" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="z" name="dorsiflexion" sign="1" positive="ankle dorsiflexed"/>
      <Angle rotation="2" axis="x" name="inversion" sign="1" positive="foot inverted"/>
      <Angle rotation="3" axis="y" name="internal_rotation" sign="1" positive="foot internally rotated (adducted)"/>
    </AngleSet>
  </Joint>

  <Joint name="left_hip" proximal="pelvis" distal="left_thigh" side="left">
    <AngleSet name="isb" sequence="ZXY" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="z" name="flexion" sign="1" positive="hip flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="-1" positive="thigh adducted"/>
      <Angle rotation="3" axis="y" name="internal_rotation" sign="-1" positive="thigh internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="left_knee" proximal="left_thigh" distal="left_shank" side="left">
    <AngleSet name="isb" sequence="ZXY" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="z" name="flexion" sign="-1" positive="knee flexed"/>
      <Angle rotation="2" axis="x" name="adduction" sign="-1" positive="varus (shank adducted)"/>
      <Angle rotation="3" axis="y" name="internal_rotation" sign="-1" positive="shank internally rotated"/>
    </AngleSet>
  </Joint>
  <Joint name="left_ankle" proximal="left_shank_malleolar" distal="left_foot" side="left">
    <AngleSet name="isb" sequence="ZXY" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="z" name="dorsiflexion" sign="1" positive="ankle dorsiflexed"/>
      <Angle rotation="2" axis="x" name="inversion" sign="-1" positive="foot inverted"/>
      <Angle rotation="3" axis="y" name="internal_rotation" sign="-1" positive="foot internally rotated (adducted)"/>
    </AngleSet>
  </Joint>
</JointkinModel>
