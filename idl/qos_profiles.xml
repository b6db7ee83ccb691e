<?xml version="1.0" encoding="UTF-8" ?>
<!--
  QoS profiles for perch participants (Fast DDS 2.9 XML), loaded at start by every participant
  (twin/dds/dds_participant.cpp; override the file with PERCH_QOS_FILE). docs/dds.md explains each
  profile and which topic uses it.

  Transports: shared memory between processes of one host, and UDPv4 bound to loopback only, so a
  test or a set of participants never reaches the network. Discovery goes to the loopback
  initial peers (participant ids 0..maxInitialPeersRange-1) instead of multicast, which loopback
  interfaces in containers often lack. For several hosts, copy this file and widen the UDP
  interface list and the initial peers (docs/dds.md).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>perch_shm</transport_id>
        <type>SHM</type>
        <!-- 4 MiB segment: a policy weights blob (~100 kB) and deep episode-step queues fit. -->
        <segment_size>4194304</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>perch_udp_loopback</transport_id>
        <type>UDPv4</type>
        <!-- Up to 32 participants per domain on this host find each other through the initial peers. -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <!-- Every interface: for hosts that talk over a network (perch_participant_network). -->
        <transport_id>perch_udp_network</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="perch_participant" is_default_profile="true">
      <rtps>
        <name>perch</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>perch_shm</transport_id>
          <transport_id>perch_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- A participant that dies is dropped after 3 s without its announcements. -->
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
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

    <!--
      UDP loopback only, no shared memory: for participants that run beside a peer which may be
      killed (SIGKILL) at any moment, i.e. the real-time twin and control (twin/dds/dds_participant.h,
      kUdpOnlyProfile). A process killed while it holds the lock of a Fast DDS shared-memory port
      leaves that lock taken; the survivor's next push to the port then throws
      boost::interprocess "Interprocess mutex timeout when locking. Possible deadlock: owner died
      without unlocking?" from a Fast DDS thread, which terminates it (seen in
      realtime_watchdog_test about once in six runs when it kills control). Over UDP a dead peer
      is only a closed socket. Discovery and timing as the default profile.
    -->
    <participant profile_name="perch_participant_udp">
      <rtps>
        <name>perch</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>perch_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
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

    <!--
      Several hosts (issue 18, docs/dds.md "Discovery", twin/dds/dds_discovery.h): UDP on every
      interface, no shared memory (a set killed on one host holds no lock another process needs),
      the standard SPDP multicast discovery, and the lease of the other profiles. With
      $PERCH_DISCOVERY_SERVERS set (perch launch's [discovery] mode = "server", or
      --discovery-server) a participant takes this profile by default and becomes a client of
      those Fast DDS discovery servers instead of multicasting. It reaches the machine's network:
      tests use it only inside network namespaces they make (tests/cluster/).
    -->
    <participant profile_name="perch_participant_network">
      <rtps>
        <name>perch</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>perch_udp_network</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period>
                <sec>0</sec>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!--
      The companion computer of a real drone (docs/px4.md, "Any DDS vendor"): Fast DDS's built-in
      transports (UDPv4 on every interface, shared memory) and the standard DDS discovery
      (SPDP multicast 239.255.0.1:7400 plus unicast), the configuration MicroXRCEAgent, ROS 2 and
      other DDS vendors (Cyclone DDS, Connext) use by default, so the bridge finds the agent on the
      same host and on another one. It reaches the machine's network: never the default here, and
      tests use it only inside network namespaces they make (tests/twin/px4/interop/).
      PERCH_DDS_PROFILE=perch_participant_companion perch px4-bridge ...
    -->
    <participant profile_name="perch_participant_companion">
      <rtps>
        <name>perch</name>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!--
      Flight data, every physics step, in lockstep and in real time: drone and observed state,
      rotor command and position setpoint. Reliable, synchronous publication (the sample leaves in
      the write() call: lowest latency), a 1 ms heartbeat so a lost packet is repaired at once.
      History: transient-local, the last 64 samples. The lockstep protocol has at most one
      unacknowledged sample per topic (the twin waits for command k before it publishes state
      k+1) apart from the step-0 handshake's identical copies, so no distinct sample is pushed
      out: nothing is lost, nothing reordered. Transient-local lets a
      reader matched a moment after the write still get the sample, and lets a participant that
      restarts pick up the step the others are waiting on.

      Data sharing is OFF (Fast DDS's default, AUTO, turns it on for these bounded, keyless types
      between processes of one host). With it, samples were lost, not only late:
        - lockstep (2026-12-19, docs/dds.md "Why data sharing is off"): a rotor command, a state or
          a setpoint written after matching never reached its reader, at step 0 and at step 10 of
          healthy episodes; the lockstep DDS tests failed in 5 of 24 runs six at a time (and once
          in CI), no lost sample in 36 with it off;
        - real time (2026-12-14): a reader works inside its writer's shared-memory pool under an
          interprocess lock; a control participant killed with SIGKILL while holding it leaves
          it taken, and the twin's next write throws boost::interprocess "Interprocess mutex
          timeout when locking. Possible deadlock: owner died without unlocking?" from a Fast DDS
          thread, which terminates it (realtime_watchdog_test).
      The price is small: lockstep 4,418 against 4,657 steps/s with it (2026-12-19, three
      interleaved rounds, within the run-to-run spread; 18 % in 2026-12-14's rounds; docs/dds.md,
      Benchmark). Best effort would be faster still but nothing would repair a lost sample: not an
      option for "nothing lost".
    -->
    <data_writer profile_name="flight_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
      </topic>
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>1</sec>
          </max_blocking_time>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>100000000</nanosec>
          </announcement_period>
        </liveliness>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>1000000</nanosec>
        </heartbeatPeriod>
        <nackResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </nackResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="flight_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>64</depth>
        </historyQos>
      </topic>
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </lease_duration>
        </liveliness>
      </qos>
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Telemetry from a real drone (the bridge) and real-time twin state for viewers: best effort,
      the newest sample only. A late or lost sample is replaced by the next one.
    -->
    <data_writer profile_name="telemetry_writer">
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
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </lease_duration>
          <announcement_period>
            <sec>0</sec>
            <nanosec>100000000</nanosec>
          </announcement_period>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="telemetry_reader">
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
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </lease_duration>
        </liveliness>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      PX4 (the real-drone bridge, docs/px4.md). PX4's uxrce_dds_client creates its writers
      (fmu/out/*) best effort, transient-local, keep last, and its readers (fmu/in/*) best effort,
      volatile, keep last, all with DDS's default liveliness (infinite lease). A reader that asks for
      a finite liveliness lease (telemetry_reader's 0.5 s) does not match such a writer, so the
      bridge reads PX4's topics with px4_reader (no lease asked). px4_writer mirrors PX4's writers
      (the tests' fake PX4 uses it); the bridge writes fmu/in/* with telemetry_writer (volatile,
      best effort: compatible with PX4's readers).
    -->
    <data_writer profile_name="px4_writer">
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
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="px4_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>8</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Latched: landing goal, twin control, policy weights. Reliable, transient-local, the last
      sample kept, so a participant that (re)starts late still receives the current one.
    -->
    <data_writer profile_name="latched_writer">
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
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="latched_reader">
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
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!--
      Episode stream (twin -> trainers): reliable, transient-local, the last 32768 samples (65 s of
      2 ms steps). Transient-local because discovery is asymmetric: a volatile trainer that matches
      a twin's writer a moment after the twin matched it would skip what was written in between
      (the first steps of the first episode). A trainer more than 32768 samples behind loses the
      oldest; the collector detects that as a gap and drops the episode (counted, logged).
      Data sharing OFF, as for the flight data (above): EpisodeStep_ is bounded and keyless, so
      AUTO would put a trainer's reader inside each twin's shared-memory pool, where a twin set
      killed with SIGKILL mid-write leaves the pool's interprocess lock taken and the trainer's
      next access throws from a Fast DDS thread (issue 18: no process may die because another did).
      Heartbeat every 500 ms (10 ms before): the trainer is not latency-bound, and each periodic
      heartbeat of this deep history takes the writer's lock for a walk over it (seen: a twin whose
      trainer had been killed and resumed spun at 100 % CPU in StatefulWriter::
      add_gaps_for_holes_in_history_ every 10 ms, so its own thread hardly got the lock; at 100 ms
      a twin catching a resumed trainer up still once stalled past its 10 s lockstep timeout).
    -->
    <data_writer profile_name="stream_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32768</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>32768</max_samples>
          <max_samples_per_instance>32768</max_samples_per_instance>
          <allocated_samples>1024</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>SYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>500000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="stream_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32768</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>32768</max_samples>
          <max_samples_per_instance>32768</max_samples_per_instance>
          <allocated_samples>1024</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
