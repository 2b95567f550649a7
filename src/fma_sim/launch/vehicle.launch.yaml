# One vehicle's offboard stack in its namespace (/<vehicle>/mocap_estimator, controller, mission);
# included once per vehicle by fleet4.launch.yaml. The vehicle parameter follows the namespace.
launch:
  - arg: {name: vehicle, description: 'vehicle name = namespace (cf1, cf2, ...)'}
  - push-ros-namespace: {namespace: $(var vehicle)}
  - node: {pkg: fma_estimator, exec: mocap_estimator, name: mocap_estimator}
  - node: {pkg: fma_planner, exec: controller, name: controller}
  - node: {pkg: fma_planner, exec: mission, name: mission}
