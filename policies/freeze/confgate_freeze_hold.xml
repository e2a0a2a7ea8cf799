<library path="confgate_freeze_hold">
  <class name="confgate/FreezeHold" type="confgate::policies::FreezeHold"
         base_class_type="confgate::sdk::HoldPolicy">
    <description>Baseline freeze-HOLD: repeats the previously issued command for as long as the gate holds.</description>
  </class>
</library>
