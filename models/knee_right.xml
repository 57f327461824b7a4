<?xml version="1.0" encoding="UTF-8"?>
<!--
  Right knee for the marker set of the source document (lecture notes
  "Quantifying Movement", homework: knee angles of a vertical jump).

  Markers: thigh cluster T1-T3, shank cluster S1-S3; landmarks measured in the
  static trial: LAT_KNEE/MED_KNEE (femoral epicondyles), LAT_ANKLE/MED_ANKLE
  (malleoli), ASIS, PSIS (right side only).

  Technical frames (LCS): the document's three-marker rule, verbatim.

  Anatomical frames (ACS): the document leaves them open; its angle names fix
  x = flexion axis (medio-lateral), y = varus/valgus axis (antero-posterior),
  z = long axis. For a right leg, +x points to the subject's right (lateral),
  +y anterior, +z proximal, which is the axis convention of Grood & Suntay
  (1983, J Biomech Eng 105:136) and of the ISB recommendation (Wu et al. 2002,
  J Biomech 35:543) up to the naming of the axes.
  - Both frames have their origin at the knee joint centre KJC, the midpoint of
    the epicondyles, so the joint transform has no offset in the static posture.
  - Thigh: z from KJC towards the proximal end. A hip joint centre needs both
    anterior superior iliac spines (Bell 1990, Harrington 2007), and this
    marker set has only the right ASIS and PSIS, so the right ASIS stands in
    for the proximal end of the thigh. It lies about 25 mm lateral and 25 mm
    anterior of where the long axis would point, so the thigh long axis tilts
    by a few degrees compared with a hip-centre construction; replace the
    landmark when a hip centre is available.
  - Shank: z from the ankle joint centre AJC (midpoint of the malleoli) to KJC.
  - Both frames take x from the epicondyles (medial to lateral), orthogonalised
    against z: the flexion axis is common to both segments at calibration,
    and tibial torsion (the malleolar axis is rotated about 12 degrees from the
    epicondylar axis in the document's static trial) does not appear as a
    static knee rotation.

  Angles of the shank ACS in the thigh ACS, two sets as in the document:
  - grood_suntay: body-fixed X-Y-Z, R = Rx(a) Ry(b) Rz(c); with x fixed in the
    thigh and z in the shank this is the Grood & Suntay joint coordinate
    system: a about the femoral flexion axis, b about the floating axis, c
    about the tibial long axis.
  - cardan_zyx: body-fixed Z-Y-X, R = Rz(psi) Ry(theta) Rx(phi), the
    document's first formula set.
  Clinical signs (right leg): a positive rotation about +x moves the foot
  forward, which is extension, so flexion = -a (and -phi). A positive rotation
  about the antero-posterior axis moves the distal shank medially (to the
  left): varus, reported as adduction = +b. A positive rotation about +z turns
  the toes medially: internal rotation = +c. A left knee mirrors these: same
  axes, adduction and internal rotation take sign -1 (see knee_left.xml once it
  exists).
-->
<JointkinModel name="knee_right" format_version="1">
  <Description>Right knee, thigh and shank clusters of three markers (source document's marker set).</Description>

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
      <SecondaryAxis axis="x" from="MED_KNEE" to="LAT_KNEE"/>
    </AnatomicalFrame>
  </Segment>

  <Segment name="shank">
    <TechnicalFrame>
      <ThreeMarkerFrame origin="S2" x_axis="S1" xz_plane="S3" min_angle_deg="1"/>
    </TechnicalFrame>
    <AnatomicalFrame origin="KJC">
      <PrimaryAxis axis="z" from="AJC" to="KJC"/>
      <SecondaryAxis axis="x" from="MED_KNEE" to="LAT_KNEE"/>
    </AnatomicalFrame>
  </Segment>

  <Joint name="knee" proximal="thigh" distal="shank" side="right">
    <AngleSet name="grood_suntay" sequence="XYZ" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="1" axis="x" name="flexion" sign="-1" offset_deg="0" positive="knee flexed"/>
      <Angle rotation="2" axis="y" name="adduction" sign="1" offset_deg="0" positive="varus (shank adducted)"/>
      <Angle rotation="3" axis="z" name="internal_rotation" sign="1" offset_deg="0" positive="shank internally rotated"/>
    </AngleSet>
    <AngleSet name="cardan_zyx" sequence="ZYX" rotation_type="body-fixed" gimbal_margin_deg="1">
      <Angle rotation="3" axis="x" name="flexion" sign="-1" offset_deg="0" positive="knee flexed"/>
      <Angle rotation="2" axis="y" name="adduction" sign="1" offset_deg="0" positive="varus (shank adducted)"/>
      <Angle rotation="1" axis="z" name="internal_rotation" sign="1" offset_deg="0" positive="shank internally rotated"/>
    </AngleSet>
  </Joint>
</JointkinModel>
