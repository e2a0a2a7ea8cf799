<library path="example_plugins">
  <class name="example/CentroidJumpProxy" type="example::CentroidJumpProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Fails a frame whose box centroid jumped further than max_jump (normalised image units) since the previous frame: a detector that switched targets or glitched.</description>
  </class>
  <class name="example/SlewLimitHold" type="example::SlewLimitHold"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>Turns the command at most max_rate_deg_s per second, towards the prediction on EXECUTE and the previous command on HOLD.</description>
  </class>
</library>
