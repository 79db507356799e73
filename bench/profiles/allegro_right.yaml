# primgrasp grasp profile (docs/grasp-profile.md) for the Allegro right hand,
# ../shared/data/hands/allegro/right_hand_collision.xml (not in this repository).
#
# Worked out with the core's kinematics (tests/test_hand_closing.py checks it): in the palm
# body's frame the fingers stand along +z and flex (j1..j3 > 0) towards +x, so the palm's face
# is its box's +x face (x = 0.0111 m); the thumb, turned into opposition by thj0 (1.396 rad, its
# upper limit), stands out along +x at z = -0.074 m and flexes (thj2, thj3 > 0) towards +z,
# towards the fingers. So: approach +x (out of the palm face), thumb -z (the thumb's side of
# the grasp), the palm frame on the palm face at z = -0.01 m, between the thumb and the
# fingers' knuckles. thj1 and the fingers' j0 turn a finger about its own long axis (its
# flexion plane), they stay where the preshape puts them: spherical splays the index and ring
# fingers' flexion planes 0.25 rad outwards. The closing joints open at their lower limits
# (the core's rule for a DOF a preshape does not name: the end opposite its closing direction).
# The opposed thumb reaches 130 mm out of the palm face, past the rules' 80 mm start: start
# 140 mm out (mug: 4 start collisions instead of 14; airplane 20 instead of 49).
schema_version: 1
standoff: 0.14
palm_link: palm
palm_offset: {position: [0.0111, 0.0, -0.01], wxyz: [1.0, 0.0, 0.0, 0.0]}
approach: [1.0, 0.0, 0.0]
thumb: [0.0, 0.0, -1.0]
preshapes:
  cylindrical: {thj0: 1.396}
  spherical: {thj0: 1.396, ffj0: 0.25, rfj0: -0.25}
close:
  ffj1: 1.0
  ffj2: 1.0
  ffj3: 1.0
  mfj1: 1.0
  mfj2: 1.0
  mfj3: 1.0
  rfj1: 1.0
  rfj2: 1.0
  rfj3: 1.0
  thj2: 1.0
  thj3: 1.0
