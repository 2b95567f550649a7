# The hover graph with the blind-hover watchdog (P4) in the vehicle's command path: the arena
# takes its commands from /cf1/onboard/cmd and flies the P4 vehicle (rate gains 100/s). Fly
# with a setpoint on /cf1/setpoint, then cut mocap (mocap outage) or the command radio
# (radio command_down); the watchdog's transitions appear on /fma/events.
params: [../params/sim.yaml, ../params/control.yaml, ../params/failsafe_blind_hover.yaml]
nodes:
  - {package: fma_sim, executable: arena,
     args: ['-p', 'arena:command_input:=onboard', '-p',
           'arena:world_file:=config/worlds/single_p4.yaml']}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_failsafe, executable: blind_hover_watchdog}
