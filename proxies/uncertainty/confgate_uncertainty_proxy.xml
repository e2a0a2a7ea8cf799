<library path="confgate_uncertainty_proxy">
  <class name="confgate/UncertaintyProxy" type="confgate::proxies::UncertaintyProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Passes when the predictor's own standard deviation of its heading is at or below max_sigma; not ready when the predictor gives none.</description>
  </class>
</library>
