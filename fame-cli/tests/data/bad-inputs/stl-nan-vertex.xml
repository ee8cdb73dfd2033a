<mujoco model="m"><asset><mesh file="mjcf/nan.stl" name="p0" scale="1 1 1"/></asset>
<worldbody><body name="0_part0" pos="0 0 0" quat="1 0 0 0"><geom type="mesh" mesh="p0"/></body></worldbody></mujoco>
