<library path="confgate_score_proxy">
  <class name="confgate/ScoreProxy" type="confgate::proxies::ScoreProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Confidence proxy: passes when the detector's score is at least min_score; a missing score counts as unknown_score.</description>
  </class>
</library>
