<?xml version="1.0" encoding="UTF-8"?>
<!--
  Left knee for the marker set of the source document (lecture notes
  "Quantifying Movement", homework: knee angles of a vertical jump), the
  mirror image of knee_right.xml.

  Marker names: the same as knee_right.xml (T1-T3, S1-S3, LAT_KNEE, MED_KNEE,
  LAT_ANKLE, MED_ANKLE, ASIS), placed on the left leg: the document's marker
  set has no side prefix, so one lab protocol serves either leg. ASIS is the
  left ASIS. For a bilateral marker set see lower_limb_bilateral.xml.

  How it differs from knee_right.xml, and why. Mirroring the lab through its
  sagittal plane (M = diag(-1, 1, 1)) turns a right leg into a left one. If
  both models used the same construction, the mirrored frames would be
  left-handed, which no rotation can describe. So the left model keeps
  right-handed frames with the same axis directions in the subject:
  - x points to the subject's RIGHT on both sides, which is MEDIAL on a left
    leg: the secondary axes run from LAT_KNEE to MED_KNEE (right knee: from
    MED_KNEE to LAT_KNEE). y is anterior and z proximal, as on the right.
    The Acs of a mirrored leg is then R_left = M R_right D with
    D = diag(-1, 1, 1), and the joint rotation R_left = D R_right D.
  - With R = Rx(a) Ry(b) Rz(c) (grood_suntay), D R D = Rx(a) Ry(-b) Rz(-c):
    flexion is unchanged and keeps sign -1; adduction (varus) and internal
    rotation change sign, so they take sign -1 here (+1 on the right).
  - cardan_zyx: R = Rz(psi) Ry(theta) Rx(phi), D R D = Rz(-psi) Ry(-theta)
    Rx(phi): the same sign changes.
  A left leg that mirrors a right one thus gets the right leg's clinical
  angles (tested: model_language_test, within 1e-9 deg).

  Everything else as in knee_right.xml, whose comments give the construction
  and its sources (Grood & Suntay 1983, J Biomech Eng 105:136; Wu et al. 2002,
  J Biomech 35:543): origins at the knee joint centre KJC, thigh z from KJC to
  the ASIS (the stand-in for a hip centre), shank z from the ankle centre AJC
  to KJC, both x from the epicondyles. Positive clinical values: flexion,
  adduction (varus) and internal rotation, on either side.
-->
<JointkinModel name="knee_left" format_version="1">
  <Description>Left knee, thigh and shank clusters of three markers (source document's marker set, left leg).</Description>

  <Landmarks>
    <Midpoint name="KJC" points="LAT_KNEE MED_KNEE"/>
    <Midpoint name="AJC" points="LAT_ANKLE MED_ANKLE"/>
  </Landmarks>

  <Segment name="thigh">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="T2" x_axis="T1" xz_plane="T3" min_angle_deg="1"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="KJC">
      <PrimaryAxis axis="z" from="KJC" to="ASIS"/>
      <SecondaryAxis axis="x" from="LAT_KNEE" to="MED_KNEE"/>
    </AnatomicalFrame>
  </Segment>

  <Segment name="shank">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="S2" x_axis="S1" xz_plane="S3" min_angle_deg="1"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="KJC">
      <PrimaryAxis axis="z" from="AJC" to="KJC"/>
      <SecondaryAxis axis="x" from="LAT_KNEE" to="MED_KNEE"/>
    </AnatomicalFrame>
  </Segment>

  <Joint name="knee" proximal="thigh" distal="shank" side="left">
    <AngleSet name="grood_suntay" sequence="XYZ" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="x" name="flexion" sign="-1" offset_deg="0" positive="knee flexed"/>
      <Angle rotation="2" axis="y" name="adduction" sign="-1" offset_deg="0" positive="varus (shank adducted)"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="-1" offset_deg="0" positive="shank internally rotated"/>
    </AngleSet>
    <AngleSet name="cardan_zyx" sequence="ZYX" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="3" axis="x" name="flexion" sign="-1" offset_deg="0" positive="knee flexed"/>
      <Angle rotation="2" axis="y" name="adduction" sign="-1" offset_deg="0" positive="varus (shank adducted)"/>
      <Angle rotation="1" axis="z" name="internal_rotation" sign="-1" offset_deg="0" positive="shank internally rotated"/>
    </AngleSet>
  </Joint>
</JointkinModel>
