# Where MuJoCo's humanoid lives: the Debian package libmujoco-samples (it
# holds its own floor, so it is its own scene).
robot: /usr/share/mujoco/model/humanoid/humanoid.xml
