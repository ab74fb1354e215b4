<?xml version="1.0" encoding="UTF-8" ?>
<!--
  bench_dds_round_trip only (loaded before deploy/qos/exo_qos.xml).

  round_trip_transport (data_writer, data_reader): the stream_1khz endpoints with Fast DDS
  data-sharing turned off. Between two processes on one host Fast DDS delivers plain (fixed-size)
  types such as JointState by data-sharing (a shared-memory history the reader reads in place)
  whatever the participant's transports; with it off the participant's transport carries the
  samples, which is what the SHM-vs-UDP figures compare. Everything else must stay equal to
  stream_1khz: the benchmark compares both profiles at start-up and refuses to run when they
  drifted apart.

  round_trip_shm (participant): shared memory only, discovery included. exo_localhost has SHM and
  UDP on 127.0.0.1, and Fast DDS 2.9 then sends every sample to each of the reader's unicast
  locators, UDP included (measured: ~2 UDP datagrams per round trip), so it cannot stand for
  "shared memory". SHM discovery never leaves the host. Segment size as exo_shm.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>round_trip_shm_only</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="round_trip_shm">
      <rtps>
        <name>exo_bench</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>round_trip_shm_only</transport_id>
        </userTransports>
      </rtps>
    </participant>
    <data_writer profile_name="round_trip_transport">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <extra_samples>64</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>5000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>250000000</nanosec>
          </announcement_period>
        </liveliness>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="round_trip_transport">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <deadline>
          <period>
            <sec>0</sec>
            <nanosec>5000000</nanosec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
