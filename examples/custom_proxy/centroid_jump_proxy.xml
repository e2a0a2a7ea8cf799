<library path="centroid_jump_proxy">
  <class name="example/CentroidJumpProxy" type="example::CentroidJumpProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Fails a frame whose box centroid jumped further than max_jump (normalised image units) since the previous frame: a detector that switched targets or glitched.</description>
  </class>
</library>
