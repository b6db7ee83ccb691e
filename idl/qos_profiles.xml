<?xml version="1.0" encoding="UTF-8" ?>
<!-- QoS profiles for perch participants (Fast DDS 2.9 XML). Loaded at start by every participant. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="perch_participant" is_default_profile="true">
      <rtps>
        <name>perch</name>
      </rtps>
    </participant>
  </profiles>
</dds>
