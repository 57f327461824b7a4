<?xml version="1.0" encoding="UTF-8"?>
<!--
  CAST lower limbs (Cappozzo et al. 1995, Clin Biomech 10:171-178) for
  marker sets with 5-marker thigh and shank clusters and one sacral marker,
  as many clinical and research labs place them (Helen Hayes and Delaware
  style pelvis, rigid-plate or wand clusters). Hips and knees, both sides.

  Markers (right side; the left side is the same with L for R):
    pelvis  RASI LASI SACR        anterior superior iliac spines; one sacral
                                  marker, which stands for the midpoint of the
                                  posterior superior iliac spines
    thigh   RTH1 .. RTH5          cluster
    shank   RSH1 .. RSH5          cluster
    knee    RKNE RKNM             lateral / medial femoral epicondyle (static trial only)
    ankle   RANK RANM             lateral / medial malleolus (static trial only)
  Dynamic trials need the pelvis and cluster markers, the static trial all.
  Each cluster is fitted by least squares in every frame (ClusterFitFrame,
  Soderkvist & Wedin 1993, J Biomech 26:1473-1477) to the markers present:
  any two of five may be missing in a frame.

  Other marker sets, one edit each (tested in tests/model_language_test.cpp):
  - 4-marker clusters: delete RTH5 LTH5 RSH5 LSH5 from the markers= lists.
  - two PSIS instead of a sacrum: the pelvis cluster becomes
    <ClusterFitFrame markers="RASI LASI RPSI LPSI" origin="RASI" axis="LASI"
    plane="RPSI"/>, and <Midpoint name="SACR" points="RPSI LPSI"/> goes first
    among the landmarks: the PSIS midpoint is the point the sacral marker
    stands for, so nothing else changes. models/lower_limb_bilateral.xml is
    this model with two PSIS, 4-marker clusters and feet.

  Axes: ISB (Wu et al. 2002, J Biomech 35:543-548), the same on both sides:
  X anterior, Y proximal along the long axis, Z to the subject's RIGHT (on
  the left, medial), as in lower_limb_bilateral.xml, whose header derives
  the left-side signs.
  - pelvis: origin at the ASIS midpoint; Z from LASI to RASI; X towards the
    ASIS midpoint from the sacral marker, orthogonalised (the ISB pelvis with
    the sacrum for the PSIS midpoint; Davis et al. 1991, Hum Mov Sci
    10:575-587, and Vicon's Plug-in Gait do the same).
  - hip joint centres: Harrington et al. 2007 (J Biomech 40:595-602), pelvic
    depth from the ASIS midpoint to the sacral marker, carried by the pelvis
    cluster.
  - thigh: origin at the hip centre; Y from the knee centre (mid epicondyles)
    to the hip centre; Z along the epicondyles, orthogonalised.
  - shank: origin at the knee centre; Y from the ankle centre (mid malleoli)
    to the knee centre; Z along the femoral epicondyles (Grood & Suntay 1983,
    J Biomech Eng 105:136-144), so the flexion axes coincide in the static
    posture.

  Angles: body-fixed Z-X-Y of the distal Acs in the proximal one (ISB joint
  coordinate systems; Grood & Suntay for the knee). Right side: hip flexion
  = +q1, knee flexion = -q1, adduction (varus) = +q2, internal rotation =
  +q3; the left side negates q2 and q3.
-->
<JointkinModel name="cast_lower_limb" format_version="1">
  <Description>CAST hips and knees, both sides: 5-marker thigh and shank clusters, ASIS and one sacral marker; ISB axes and joint coordinate systems.</Description>

  <Landmarks>
    <Midpoint name="MID_ASIS" points="RASI LASI"/>
    <HipJointCentre name="RHJC" method="harrington" side="right" asis_right="RASI" asis_left="LASI" sacrum="SACR" segment="pelvis"/>
    <HipJointCentre name="LHJC" method="harrington" side="left" asis_right="RASI" asis_left="LASI" sacrum="SACR" segment="pelvis"/>
    <Midpoint name="RKJC" points="RKNE RKNM" segment="right_thigh"/>
    <Midpoint name="LKJC" points="LKNE LKNM" segment="left_thigh"/>
    <Midpoint name="RAJC" points="RANK RANM"/>
    <Midpoint name="LAJC" points="LANK LANM"/>
  </Landmarks>

  <Segment name="pelvis">
    <TechnicalFrame>
      <ClusterFitFrame markers="RASI LASI SACR" origin="RASI" axis="LASI" plane="SACR"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="MID_ASIS">
      <PrimaryAxis axis="z" from="LASI" to="RASI"/>
      <SecondaryAxis axis="x" from="SACR" to="MID_ASIS"/>
    </AnatomicalFrame>
  </Segment>

  <Segment name="right_thigh">
    <TechnicalFrame>
      <ClusterFitFrame markers="RTH1 RTH2 RTH3 RTH4 RTH5" origin="RTH1" axis="RTH2" plane="RTH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RHJC">
      <PrimaryAxis axis="y" from="RKJC" to="RHJC"/>
      <SecondaryAxis axis="z" from="RKNM" to="RKNE"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="right_shank">
    <TechnicalFrame>
      <ClusterFitFrame markers="RSH1 RSH2 RSH3 RSH4 RSH5" origin="RSH1" axis="RSH2" plane="RSH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="RKJC">
      <PrimaryAxis axis="y" from="RAJC" to="RKJC"/>
      <SecondaryAxis axis="z" from="RKNM" to="RKNE"/>
    </AnatomicalFrame>
  </Segment>

  <!-- Left limb: the mirror image, medio-lateral directions reversed so Z points right -->
  <Segment name="left_thigh">
    <TechnicalFrame>
      <ClusterFitFrame markers="LTH1 LTH2 LTH3 LTH4 LTH5" origin="LTH1" axis="LTH2" plane="LTH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LHJC">
      <PrimaryAxis axis="y" from="LKJC" to="LHJC"/>
      <SecondaryAxis axis="z" from="LKNE" to="LKNM"/>
    </AnatomicalFrame>
  </Segment>
  <Segment name="left_shank">
    <TechnicalFrame>
      <ClusterFitFrame markers="LSH1 LSH2 LSH3 LSH4 LSH5" origin="LSH1" axis="LSH2" plane="LSH3"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="LKJC">
      <PrimaryAxis axis="y" from="LAJC" to="LKJC"/>
      <SecondaryAxis axis="z" from="LKNE" to="LKNM"/>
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
</JointkinModel>
