site_name: confgate
docs_dir: docs
strict: true
nav:
  - Home: index.md
  - "Replay your own data": replay.md
  - "Front end and real data": front-end.md
  - "Evaluation": evaluation.md
  - "Nodes, DDS and ROS 2": nodes-and-ros2.md
  - "Reliability": reliability.md
  - "The decision layer and its configuration": decision-layer.md
  - "Configuration reference": configuration.md
  - "Writing plugins": plugins.md
  - "Design": design.md
  - "Performance": performance.md
  - "Measurement log": measurement-log.md
  - "ROS 2 interop guide": ros2-interop.md
  - "A custom proxy, out of tree": custom-proxy.md
  - "Building, installing, testing": building.md
