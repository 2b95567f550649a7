# Blind-hover watchdog (P4) with the live Foxglove view: cut mocap or the radio and watch the
# body turn orange (blind hover) / red (motors off).   fma inject mocap-outage --duration 3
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
  - {package: fma_sim, executable: viz,
     args: ['-p', 'viz:port:=8765', '-p', 'viz:world_file:=config/worlds/single_p4.yaml']}
ready_timeout: 60
