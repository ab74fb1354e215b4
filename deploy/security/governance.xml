<?xml version="1.0" encoding="UTF-8"?>
<!--
  DDS-Security governance of the HUALEX control stack (signed by deploy/exo-security into
  <dir>/governance.p7s). Every domain: only participants with a certificate of our CA and a valid
  permissions document may join (allow_unauthenticated_participants false, join access control);
  endpoint discovery is encrypted, so an outsider does not even learn the topic names; every topic
  is read- and write-access-controlled (the role table in deploy/security/roles decides who may
  publish or subscribe what).

  Payload protection, topic by topic (README, "Security"):
    policy_snapshot, transition_batch  ENCRYPT: the learner's traffic, the part that may cross
                                       machines (the learner on a workstation).
    everything else (the 1 kHz streams joint_command, joint_state, sensor_frame, gait_phase,
    sim_truth, and the status topics)  no payload protection: Fast DDS 2.9 turns data-sharing off
                                       on any payload- or submessage-protected endpoint, and the 1 kHz
                                       write then goes through the SHM transport, which allocates on
                                       the real-time thread and adds latency. Authentication and
                                       access control still keep every unauthenticated participant
                                       (and every role without the grant) off these topics.
                                       `exo-security init --encrypt-commands` adds ENCRYPT for
                                       joint_command (measured in the README: ~230 us median,
                                       ~7 allocations per command on the control thread).
  rtps_protection_kind NONE for the same reason (it would protect every submessage).
-->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range>
          <min>0</min>
          <max>232</max>
        </id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*/policy_snapshot</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <topic_rule>
          <topic_expression>*/transition_batch</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <!-- exo-security init --encrypt-commands puts the joint_command rule here -->
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>NONE</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
