<library path="confgate_blend_hold">
  <class name="confgate/BoundedBlendHold" type="confgate::policies::BoundedBlendHold"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>Bounded blend: during HOLD the command moves a fraction alpha (rho after max_hold held frames) of the way towards the prediction, along the shorter arc.</description>
  </class>
</library>
