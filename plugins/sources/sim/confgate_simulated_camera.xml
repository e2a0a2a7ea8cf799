<library path="confgate_simulated_camera">
  <class name="confgate/SimulatedCamera" type="confgate::sources::SimulatedCamera"
         base_class_type="confgate::sdk::DetectionSource">
    <description>Indoor-arena simulator: a hovering UAV camera sees a UGV drive a scripted path. Geometric mode projects the UGV box and adds a detector-noise model; vision mode renders frames and detects the box on the pixels.</description>
  </class>
</library>
