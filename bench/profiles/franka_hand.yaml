# primgrasp grasp profile (docs/grasp-profile.md) for the Franka (FR3) hand,
# ../shared/data/hands/franka_hand/franka_hand.urdf (not in this repository).
# The palm frame sits on the fingers' joint plane, 58.4 mm above the hand's flange frame; the
# fingers open along +-y (up to 40 mm each, an 80 mm opening) and close on their mimic DOF.
schema_version: 1
palm_link: fr3_hand
palm_offset: {position: [0.0, 0.0, 0.0584], wxyz: [1.0, 0.0, 0.0, 0.0]}
approach: [0.0, 0.0, 1.0]
thumb: [0.0, -1.0, 0.0]
preshapes:
  cylindrical: {fr3_finger_joint1: 0.04}
  spherical: {fr3_finger_joint1: 0.04}
close: {fr3_finger_joint1: -1.0}
