# Where the Unitree G1's MJCF lives: the shared folder beside the repository
# (never copied in). `ginga dance --robot unitree_g1` finds it through this file.
robot: ../../../shared/robots/unitree_g1/g1.xml
scene: scene.xml   # Menagerie's scene.xml with the noslip pass (docs/method.md s.9)
