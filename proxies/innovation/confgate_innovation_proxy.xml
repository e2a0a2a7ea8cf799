<library path="confgate_innovation_proxy">
  <class name="confgate/InnovationProxy" type="confgate::proxies::InnovationProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Consistency proxy: a constant-turn-rate Kalman filter on the heading; passes when the new prediction's normalised innovation squared is at most max_nis.</description>
  </class>
</library>
