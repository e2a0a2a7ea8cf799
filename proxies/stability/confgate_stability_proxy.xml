<library path="confgate_stability_proxy">
  <class name="confgate/StabilityProxy" type="confgate::proxies::StabilityProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Stability proxy: rolling population std of the last `window` predicted headings (seam-safe); passes when ready and at most tau_sigma.</description>
  </class>
</library>
