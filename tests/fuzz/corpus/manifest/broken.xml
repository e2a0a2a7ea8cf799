<library path="fixture_broken">
  <class name="fixture/Broken" type="fixture::Broken"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>unclosed element
  </class>
</library>
