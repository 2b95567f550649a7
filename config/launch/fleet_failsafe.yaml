# The fleet with both failsafes per vehicle: each vehicle's controller publishes on
# /<v>/nominal/cmd, its relaxed_hover (P3, propeller loss) forwards to /<v>/cmd, the radio
# carries it, and its blind_hover_watchdog (P4, mocap or command-radio loss) sits between the
# radio and the firmware (arena command_input: onboard). No mission: send setpoints on
# /<v>/setpoint (or run config/scenarios/fleet_faults.yaml). Faults per vehicle, e.g.
#   fma inject mocap-outage --vehicle cf1 --duration 6
#   fma inject propeller-failure --vehicle cf2 --props 4
#   fma inject radio-dropout --vehicle cf3 --channel command
#   fma launch config/launch/fleet_failsafe.yaml [--world config/worlds/fleet4_p4.yaml] [--vehicles cf1 cf2]
world: ../worlds/fleet4_p4.yaml
params: [../params/sim.yaml, ../params/control.yaml, ../params/failsafe.yaml,
         ../params/failsafe_blind_hover.yaml]
nodes:
  - {package: fma_sim, executable: arena,
     parameters: {world_file: $(world), command_input: onboard}}
  - {package: fma_sim, executable: mocap, parameters: {vehicles: $(vehicles)}}
  - {package: fma_sim, executable: radio, parameters: {vehicles: $(vehicles)}}
per_vehicle:
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller,
     args: ['-r', '/$(vehicle)/cmd:=/$(vehicle)/nominal/cmd']}
  - {package: fma_failsafe, executable: relaxed_hover, parameters: {world_file: $(world)}}
  - {package: fma_failsafe, executable: blind_hover_watchdog, parameters: {world_file: $(world)}}
ready_timeout: 240
