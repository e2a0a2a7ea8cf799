<library path="confgate_shaping_policies">
  <class name="confgate/RateLimitHold" type="confgate::policies::RateLimitHold"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>Limits how fast the command may turn (max_rate_deg_s, dt from stamps) on EXECUTE and HOLD frames; freezes or blends while holding.</description>
  </class>
  <class name="confgate/LowPassHold" type="confgate::policies::LowPassHold"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>First-order low-pass of the prediction (time constant tau), on every frame or only while executing.</description>
  </class>
  <class name="confgate/MedianHold" type="confgate::policies::MedianHold"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>Running median of the last window predictions (on the circle), on every frame or only while executing.</description>
  </class>
</library>
