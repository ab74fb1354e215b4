<?xml version="1.0" encoding="UTF-8" ?>
<!--
  HUALEX control stack: Fast DDS 2.9 QoS profiles, loaded by name by common/dds (DdsContext).
  See deploy/qos/README.md for the table of topic kinds, their QoS and why.

  Participant profiles
    exo_localhost  DEFAULT of the simulated cluster, tests and benchmarks: SHM + UDPv4 on 127.0.0.1,
                   discovery by loopback unicast only.
    exo_udp_only   UDPv4 only, no SHM: base for a process in another network namespace (the learner
                   behind a veth pair). Its addresses are the namespace's, known only at run time, so
                   the interface whitelist and the initial peers are filled in code from the service
                   configuration (DdsContextConfig::transport, kind "udp"); this profile keeps the
                   rest (lease, announcements, name) in one place.
    exo_network    real multi-machine deployments: builtin transports (all interfaces, multicast
                   discovery). NEVER the default; select it explicitly.
    exo_discovery_server, exo_discovery_client
                   multi-machine deployments WITHOUT multicast: Fast DDS Discovery Server. The
                   robot runs the server (exo-discovery.service: fast-discovery-server -x
                   exo_discovery_server@<this file>), every service is its client and discovers
                   the others through it only. The server's address is 127.0.0.1:11811 here (one
                   machine); for two machines replace it, in both profiles, by the robot's address
                   (README, "The learner on another machine"). Select the client with
                   participant_profile = exo_discovery_client.

  Endpoint profiles (each a data_writer and a data_reader of the same name, kept compatible:
  offered deadline <= requested deadline, reliable writer >= reader, same durability or stronger
  on the writer)
    stream_1khz  sensor frames, joint state, joint commands, gait phase, sim truth
    stream_1khz_log  (reader only) the same stream with KEEP_LAST 64 for scoring readers
    policy       policy snapshots (actor weights)
    status       controller, learner and gateway status
    batch        transition batches
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- Shared memory: the fast path between processes on this host once discovery is done.
           2 MiB segments so a policy snapshot of several hundred KiB fits without being split
           into many tiny fragments. -->
      <transport_descriptor>
        <transport_id>exo_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
      </transport_descriptor>
      <!-- UDPv4 restricted to the loopback interface. maxInitialPeersRange: an initial peer given
           without a port is expanded to the well-known metatraffic unicast ports of participant
           ids 0..(range-1) of the domain, port = 7400 + 250 * domain + 10 + 2 * participant_id
           (RTPS 2.2 9.6.1.1, Fast DDS defaults PB=7400 DG=250 PG=2 d1=10). Every process creates
           one participant and takes the next free id; within one process Fast DDS 2.9 hands out
           ids from a counter that never goes back (a test binary that creates and deletes
           participants one after the other, or a container of several components, uses up ids),
           and two participants whose ids are both beyond the range never meet. 32 covers the 7
           cluster processes, a composed chain of 4 and tools or test binaries with margin; the
           default of 4 would leave later processes undiscovered until they announce themselves. -->
      <transport_descriptor>
        <transport_id>exo_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- UDPv4 without whitelist for exo_udp_only: DdsContext replaces this descriptor by one
           whose whitelist is the namespace's addresses (TransportKind::udp). -->
      <!-- The Discovery Server's UDPv4: its own address only (exo_discovery_server). -->
      <transport_descriptor>
        <transport_id>exo_udp_discovery_server</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address><!-- discovery server address -->
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>exo_udp_any</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Network hygiene (DESIGN.md): builtin transports off (they would listen and multicast on
         every interface); metatraffic unicast on 127.0.0.1 only and no metatraffic multicast
         locator (Fast DDS adds the default multicast group only when both metatraffic lists are
         empty); discovery reaches the other participants through the loopback initial peers.
         The default (user data) unicast list is left empty on purpose: Fast DDS then takes one
         locator per user transport, i.e. SHM plus UDP on the whitelisted 127.0.0.1. -->
    <participant profile_name="exo_localhost" is_default_profile="true">
      <rtps>
        <name>exo</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>exo_shm</transport_id>
          <transport_id>exo_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- A peer that vanishes without saying goodbye (crash, kill -9) is dropped after 3 s;
                 announcements at 1 s leave two to be lost first. -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
            <!-- Fast bursts at startup so the cluster is connected within ~0.5 s. -->
            <initialAnnouncements>
              <count>5</count>
              <period>
                <sec>0</sec>
                <nanosec>100000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <!-- No port: expanded to participant ids 0..15 of this domain (see exo_udp_loopback). -->
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- Base of the "udp" transport override (learner in its own network namespace): no SHM,
         since shared memory does not cross the namespace boundary in the way the veth test
         intends to exercise; whitelist, metatraffic locators and initial peers are set in code
         from the configuration because the veth addresses are known only at run time. Used as is
         (without override) it is UDP on all interfaces: do not. -->
    <participant profile_name="exo_udp_only">
      <rtps>
        <name>exo</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>exo_udp_any</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
        </builtin>
      </rtps>
    </participant>

    <!-- Real multi-machine deployment: Fast DDS builtin transports (SHM + UDPv4 on all
         interfaces) and standard multicast discovery. Never the default: it announces every
         interface's address and multicasts on all of them. Select with participant_profile =
         exo_network on an isolated robot network only. -->
    <participant profile_name="exo_network">
      <rtps>
        <name>exo</name>
        <useBuiltinTransports>true</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Discovery Server (no multicast anywhere): the server answers the clients' discovery
         over unicast UDP and tells each of the others; the clients never announce to anyone
         else (no initial peers, no multicast). Server id 0: the GUID prefix fast-discovery-server
         gives id 0, so `-i 0` and this profile are the same server. The three lines marked
         "discovery server address" must name the same address (the README's sed edits them).
         The clients' UDP has no whitelist (a real network; the services' transport option "udp"
         with their interface addresses narrows it, as the test does) and they keep shared
         memory for the services on the robot itself. -->
    <participant profile_name="exo_discovery_server">
      <!-- The server serves one DDS domain: the services' (their "domain" setting). -->
      <domainId>0</domainId><!-- discovery server domain -->
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <name>exo_discovery_server</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>exo_udp_discovery_server</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4><address>127.0.0.1</address><port>11811</port></udpv4><!-- discovery server address -->
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>

    <participant profile_name="exo_discovery_client">
      <rtps>
        <name>exo</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>exo_shm</transport_id>
          <transport_id>exo_udp_any</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4><address>127.0.0.1</address><port>11811</port></udpv4><!-- discovery server address -->
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <avoid_builtin_multicast>true</avoid_builtin_multicast>
        </builtin>
      </rtps>
    </participant>

    <!-- stream_1khz: the 1 kHz state/command streams. Only the newest sample matters to a control
         loop: a retransmitted old sample is worse than none, so BEST_EFFORT, KEEP_LAST 1,
         VOLATILE (a late joiner wants the next sample, not history). The writer never blocks and
         never waits for acks. Deadline 5 ms = 5 missed periods: a stalled producer is reported
         within 5 ms without flagging ordinary scheduler jitter. Liveliness AUTOMATIC with 1 s
         lease: a peer whose process is gone (not only quiet) is declared not alive. Synchronous
         publishing: the sample goes out in the write() call (a copy to SHM or one sendto on
         loopback), no extra thread between the loop and the wire. Data sharing AUTOMATIC (Fast
         DDS's default, spelled out because the real-time path depends on it): between processes
         on this host the bounded 1 kHz types are written straight into the writer's shared
         history, and write() allocates nothing; with data sharing OFF every write goes through
         the SHM transport, which allocates about 3 times per write (SharedMemTransport::
         copy_to_shared_buffer; measured with exo-controller and exo-gateway with count_allocations).
         extra_samples 64: with data sharing the writer's shared pool is depth + extra_samples
         payloads (Fast DDS's default extra 1: a ring of 2), and a reader more than that behind is
         "overtaken". On that path Fast DDS 2.9.1 (Debian 12) can index past the writer's shared
         history and SIGSEGV the reading process (ReaderPool/DataSharingPayloadPool::advance, fixed
         upstream by eProsima/Fast-DDS#4321, not in 2.9.x): exo-gait died that way in
         test_gait_service under load, a reader of a 4 kHz burst lagging 2 samples. 64 more
         preallocated payloads (a few tens of KiB of shared memory per writer, nothing allocated
         per write) make overtaking need a reader 65 samples behind, 65 ms at 1 kHz. KEEP_LAST 1 is
         unchanged: the writer keeps one sample, the pool only delays the reuse of its payloads. -->
    <data_writer profile_name="stream_1khz">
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
          <kind>AUTOMATIC</kind>
        </data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="stream_1khz">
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
          <kind>AUTOMATIC</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!-- stream_1khz_log: the same stream for readers that must see every sample (the monitor's
         scoring, a test recording a run): best-effort like the writer, but 64 samples deep, so a
         burst of two samples in one millisecond is not overwritten before the reader takes it. -->
    <data_reader profile_name="stream_1khz_log">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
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
      </qos>
    </data_reader>

    <!-- policy: actor weights. The controller must get the newest policy even if it starts (or
         restarts) after the learner published it, and must never get a half-old one: RELIABLE +
         TRANSIENT_LOCAL + KEEP_LAST 1 (the newest snapshot supersedes all older ones, so history
         beyond 1 only costs memory). No deadline: the learner's rate is configurable and a stale
         policy is judged by the controller from the snapshot's version and stamp (it falls back to
         default gains). Liveliness 1 s detects a dead learner. ASYNCHRONOUS publishing: a
         snapshot may be hundreds of KiB and fragmented; the learner's thread must not wait for
         that. max_blocking_time 1 ms: write() never stalls the learner for long; a failure is
         counted (Writer::counters().write_failures) and the next snapshot replaces it.
         DYNAMIC_REUSABLE: the type's bound is 1 MiB; preallocating it per history slot on every
         reader would waste memory for snapshots that are typically a few KiB. -->
    <data_writer profile_name="policy">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>1000000</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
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
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="policy">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>

    <!-- status: controller/learner/gateway status, published periodically (>= 1 Hz). Every
         sample is a complete snapshot with cumulative counters, so it supersedes the previous
         one: a lost sample costs nothing and the next arrives within a period. Hence BEST_EFFORT
         + KEEP_LAST 1 + VOLATILE: no ack/heartbeat traffic, no retransmission of stale values,
         and the controller (which publishes status from its 1 kHz process) can never be made to
         wait by a slow monitor. Deadline 2 s: a status writer silent for two periods is
         reported. -->
    <data_writer profile_name="status">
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
            <sec>2</sec>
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
      </qos>
    </data_writer>
    <data_reader profile_name="status">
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
            <sec>2</sec>
          </period>
        </deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- batch: transition batches (controller -> learner, ~10 Hz). Every batch is training data
         the learner should see, so RELIABLE; KEEP_LAST 32 (3.2 s at 10 Hz) rides out a learner
         that is busy with an update or a network hiccup, while bounding memory; older batches are
         dropped rather than blocking: with KEEP_LAST a full history replaces its oldest sample,
         so write() does not wait for acks (max_blocking_time 1 ms bounds the remaining cases,
         failures are counted). VOLATILE: a learner joining late starts from fresh data (it
         resumes from its own checkpoint, not from old transitions). No deadline: the controller
         produces batches whenever it runs; liveliness 1 s detects a dead controller.
         DYNAMIC_REUSABLE for the 512-transition bound, as for policy. -->
    <data_writer profile_name="batch">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>0</sec>
            <nanosec>1000000</nanosec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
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
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="batch">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>1</sec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
