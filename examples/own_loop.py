"""Walk the shipped robot 4 steps with the controller in a plain MuJoCo loop (README, "Your own loop")."""

import mujoco

import compliant_walk as cw

model = mujoco.MjModel.from_xml_path(str(cw.robot_xml_path()))  # the robot on a floor; physics step 1 ms
data = mujoco.MjData(model)
gait = cw.GaitParams(steps=4)
controller = cw.CompliantWalkController(gait)  # its own model of the robot; control period 2 ms
cw.standing_pose(model, data, gait=gait)  # the pose simulate() starts from
motors = [model.actuator(name).id for name in controller.names.motors]  # torques come in robot.joints order
collector = cw.pause_collector()  # no garbage collection inside a cycle
try:
    cycle = 0
    while not controller.finished and data.time < 30.0:  # walked, and stood 1 s
        cw.collect_between_cycles(cycle)
        data.ctrl[motors] = controller.step(cw.read_sensors(model, data, data.time))
        mujoco.mj_step(model, data, nstep=2)  # one control period
        cycle += 1
finally:
    cw.resume_collector(collector)
print(f"trunk at x = {data.qpos[0]:.3f} m after {data.time:.1f} s; controller {controller.mode.name}")
