//! Byte-for-byte tests from the reference vectors (ARCOS.md §10, VISCA.md §8).

use crate::common::hex;
use robot_io::arcos::command::{number as n, Arg, CommandPacket};
use robot_io::arcos::params::RobotParams;
use robot_io::arcos::sip::Sip;
use robot_io::arcos::state::{Odometry, RobotState};
use robot_io::arcos::{BumpStall, Command, ConfigPacket, Decoder, Packet, ServerPacket, SyncReply};
use robot_io::visca::command::{
    Command as V, Corner, Inquiry, PanDirection as P, TiltDirection as T,
};
use robot_io::visca::{Frame, Reply};
use robot_io::ViscaErrorCode;

/// (id, command, bytes) — ARCOS.md §10.
fn arcos_commands() -> Vec<(&'static str, CommandPacket, &'static str)> {
    let c = |num, arg| CommandPacket::new(num, arg);
    vec![
        ("V1", Command::Sync0.to_wire(), "FA FB 03 00 00 00"),
        ("V2", Command::Sync1.to_wire(), "FA FB 03 01 00 01"),
        ("V3", Command::Sync2.to_wire(), "FA FB 03 02 00 02"),
        ("V4", Command::Open.to_wire(), "FA FB 06 01 3B 01 00 02 3B"),
        (
            "V5",
            Command::Enable(true).to_wire(),
            "FA FB 06 04 3B 01 00 05 3B",
        ),
        (
            "V5b",
            Command::Enable(false).to_wire(),
            "FA FB 06 04 3B 00 00 04 3B",
        ),
        (
            "V6",
            Command::Vel(300).to_wire(),
            "FA FB 06 0B 3B 2C 01 37 3C",
        ),
        (
            "V7",
            Command::Vel(-300).to_wire(),
            "FA FB 06 0B 1B 2C 01 37 1C",
        ),
        (
            "V8",
            Command::RVel(20).to_wire(),
            "FA FB 06 15 3B 14 00 29 3B",
        ),
        (
            "V8b",
            Command::RVel(-20).to_wire(),
            "FA FB 06 15 1B 14 00 29 1B",
        ),
        (
            "V9",
            Command::Vel(250).to_wire(),
            "FA FB 06 0B 3B FA 00 05 3B",
        ),
        (
            "V10",
            Command::SetAccel(-300).to_wire(),
            "FA FB 06 05 1B 2C 01 31 1C",
        ),
        (
            "V11",
            Command::Close.to_wire(),
            "FA FB 06 02 3B 01 00 03 3B",
        ),
        (
            "V13",
            Command::Config.to_wire(),
            "FA FB 06 12 3B 01 00 13 3B",
        ),
        (
            "V14",
            Command::Head(90).to_wire(),
            "FA FB 06 0C 3B 5A 00 66 3B",
        ),
        (
            "V15",
            Command::DHead(-45).to_wire(),
            "FA FB 06 0D 1B 2D 00 3A 1B",
        ),
        (
            "V16",
            Command::Move(1000).to_wire(),
            "FA FB 06 08 3B E8 03 F0 3E",
        ),
        (
            "V17",
            Command::Sonar(false).to_wire(),
            "FA FB 06 1C 3B 00 00 1C 3B",
        ),
        ("V18", Command::Stop.to_wire(), "FA FB 03 1D 00 1D"),
        ("V19", Command::EStop.to_wire(), "FA FB 03 37 00 37"),
        ("V20", Command::ResetOdometry.to_wire(), "FA FB 03 07 00 07"),
        (
            "V21",
            Command::Vel2 {
                left: 10,
                right: -5,
            }
            .to_wire(),
            "FA FB 06 20 3B FB 0A 1B 45",
        ),
        (
            "V22",
            Command::Vel2 {
                left: -5,
                right: 10,
            }
            .to_wire(),
            "FA FB 06 20 1B F6 04 16 1F",
        ),
        (
            "V23",
            c(n::DIGOUT, Arg::packed(0xFF, 0x01)),
            "FA FB 06 1E 1B FF 00 1D 1B",
        ),
        (
            "V24",
            c(n::SAY, Arg::Str(vec![0x0A, 0x3C])),
            "FA FB 07 0F 2B 02 0A 3C 11 09",
        ),
        (
            "V25",
            c(n::POLLING, Arg::Str(vec![1, 2, 3])),
            "FA FB 08 03 2B 03 01 02 03 08 2F",
        ),
        (
            "BUMPSTALL",
            Command::BumpStall(BumpStall::Both).to_wire(),
            "FA FB 06 2C 3B 03 00 2F 3B",
        ),
    ]
}

#[test]
fn arcos_commands_encode_and_decode_byte_for_byte() {
    for (id, cmd, bytes) in arcos_commands() {
        let want = hex(bytes);
        assert_eq!(cmd.encode().unwrap(), want, "{id} encode");
        let back = CommandPacket::from_packet(&Packet::decode(&want).unwrap()).unwrap();
        assert_eq!(back, cmd, "{id} decode");
    }
}

#[test]
fn vel2_packed_values_unpack_to_wheels() {
    // V22 arrives as −1270; the server negates, takes the 16-bit pattern, splits it.
    let p = Packet::decode(&hex("FA FB 06 20 1B F6 04 16 1F")).unwrap();
    let c = CommandPacket::from_packet(&p).unwrap();
    assert_eq!(c.arg, Arg::Int(-1270));
    let (hi, lo) = Arg::unpack(-1270);
    assert_eq!((hi as i8, lo as i8), (-5, 10));
}

#[test]
fn string_argument_with_uncounted_nul_is_accepted() {
    // ARIA's comStr appends a NUL that the length byte does not count.
    let a = Arg::decode(&[0x2B, 0x02, 0x0A, 0x3C, 0x00]).unwrap();
    assert_eq!(a, Arg::Str(vec![0x0A, 0x3C]));
    assert!(Arg::decode(&[0x2B, 0x05, 1]).is_err());
    assert!(Arg::decode(&[0x77, 0, 0]).is_err());
}

#[test]
fn v12_sync2_reply() {
    let bytes = hex(
        "FA FB 1A 02 4D 6F 62 69 6C 65 53 69 6D 00 50 69 6F 6E 65 65 72 00 70 33 61 74 00 8F 42",
    );
    let reply = SyncReply {
        name: "MobileSim".into(),
        class: "Pioneer".into(),
        subclass: "p3at".into(),
    };
    assert_eq!(reply.to_packet().encode().unwrap(), bytes);
    let back = ServerPacket::parse(&Packet::decode(&bytes).unwrap()).unwrap();
    assert_eq!(back, ServerPacket::Sync2(reply));
}

const V26: &str = "FA FB 28 32 E8 03 F8 7F 00 04 64 00 78 00 7D 01 02 00 00 1F 00 00 02 \
                   03 DC 05 04 40 06 00 00 00 FF 00 7D 00 00 13 00 00 00 38 9F";

#[test]
fn v26_sample_sip_decodes_as_aria_reported() {
    let p = Packet::decode(&hex(V26)).unwrap();
    let sip = Sip::parse(&p).unwrap();
    assert_eq!((sip.x, sip.y, sip.theta), (1000, 32760, 1024));
    assert_eq!((sip.left_vel, sip.right_vel, sip.battery), (100, 120, 125));
    assert!(sip.left_stalled() && !sip.right_stalled());
    assert_eq!(sip.front_bumpers(), 1);
    assert_eq!(sip.flags, 0x1F);
    assert_eq!(sip.sonar.len(), 2);
    assert_eq!((sip.sonar[0].disc, sip.sonar[0].range), (3, 1500));
    assert_eq!((sip.sonar[1].disc, sip.sonar[1].range), (4, 1600));
    let tail = sip.tail.unwrap();
    assert_eq!(tail.digital_in, 0xFF);
    assert_eq!(tail.battery_x10, Some(125));
    assert_eq!(tail.rot_vel, Some(19));
    assert_eq!(tail.fault_flags, Some(0));

    // Physical units for subtype p3at (0.465 mm/count) and p3at-sh (1 mm/count). The first SIP
    // is the odometry reference, so check the raw conversion on a fresh state against ARIA's
    // "raw encoder pose" (465.0, 15233.4, 90° with the exact 2π/4096).
    let params = RobotParams::p3at();
    assert!((f64::from(sip.x) * params.dist_conv_mm - 465.0).abs() < 1e-9);
    assert!((f64::from(sip.y) * params.dist_conv_mm - 15233.4).abs() < 1e-6);
    assert!((f64::from(sip.y) * RobotParams::p3at_sh().dist_conv_mm - 32760.0).abs() < 1e-9);
    let mut state = RobotState::default();
    state.apply(&sip, &params, &mut Odometry::new());
    // The raw pose is ARIA's raw encoder pose; the session pose starts at (0, 0, 0).
    let raw = state.raw_pose;
    assert!((raw.x_mm - 465.0).abs() < 1e-9 && (raw.y_mm - 15233.4).abs() < 1e-6);
    assert!((raw.theta_deg - 90.0).abs() < 1e-9);
    assert_eq!(
        (state.pose.x_mm, state.pose.y_mm, state.pose.theta_deg),
        (0.0, 0.0, 0.0)
    );
    assert!((state.velocity_mm_s - 110.0).abs() < 1e-9);
    assert!((state.rotational_velocity_deg_s - 1.9).abs() < 1e-9);
    assert!((state.battery_volts - 12.5).abs() < 1e-9);
    assert!(state.motors_enabled && state.sonar_enabled);
    assert_eq!(state.sonar[0].geometry.heading_deg, 10.0);
    // Re-encoding our parse gives a SIP whose fixed part and sonar are byte-identical.
    let again = sip.to_packet().encode().unwrap();
    assert_eq!(again[3..33], hex(V26)[3..33]);
}

#[test]
fn mobilesim_rest_sip_round_trips() {
    let mut b = hex("FA FB 56 32");
    b.extend_from_slice(&[0; 10]);
    b.extend_from_slice(&hex("82 00 00 00 00 1F 00 00 10"));
    for i in 0..16u8 {
        b.extend_from_slice(&[i, 0x88, 0x13]);
    }
    b.extend_from_slice(&hex("00 00 00 FF FF 82 00 00 00 00 00 00 00 00 81 00"));
    let sum = robot_io::arcos::checksum(&b[3..]);
    b.extend_from_slice(&sum.to_be_bytes());
    assert_eq!(b.len(), 89);
    assert_eq!(
        &b[87..],
        &hex("E8 2B")[..],
        "checksum of the recorded MobileSim SIP"
    );
    let sip = Sip::parse(&Packet::decode(&b).unwrap()).unwrap();
    assert_eq!(sip.sonar.len(), 16);
    assert!(sip.sonar.iter().all(|s| s.range == 5000));
    assert_eq!(sip.battery, 0x82);
}

#[test]
fn config_round_trips_and_truncated_config_reads_zero() {
    let c = ConfigPacket::mobilesim_like("MobileSim", "p3at");
    let p = c.to_packet();
    assert_eq!(p.kind, 0x20);
    assert!(p.encode().unwrap().len() <= 200);
    let back = ConfigPacket::parse(&p).unwrap();
    assert_eq!(back, c);
    assert_eq!(back.watchdog_ms, 2000);
    assert_eq!(back.autobaud, 2);
    // Cut after the firmware version string: ARIA reads the rest as zero.
    let cut = p.data.windows(4).position(|w| w == b"S.0\0").unwrap();
    let short = Packet::new(0x20, p.data[..cut + 4].to_vec());
    let s = ConfigPacket::parse(&short).unwrap();
    assert_eq!(s.version, "S.0");
    assert_eq!(s.lat_vel_top, 0);
    assert_eq!(s.trans_acc, 300);
}

#[test]
fn bad_checksum_is_rejected_with_evidence() {
    let mut b = hex("FA FB 06 0B 3B 2C 01 37 3C");
    b[8] = 0x3D;
    match Packet::decode(&b) {
        Err(robot_io::Error::BadChecksum { expected, got }) => {
            assert_eq!((expected, got), (0x373C, 0x373D));
        }
        other => panic!("{other:?}"),
    }
    let mut d = Decoder::new();
    d.push(&b);
    assert!(d.next_packet().is_none());
    assert_eq!(d.stats().bad_checksums, 1);
}

/// (id, command, bytes) — VISCA.md §8, camera 1.
#[test]
fn visca_commands_encode_and_parse_byte_for_byte() {
    let cases: Vec<(&str, V, &str)> = vec![
        ("1", V::AddressSet, "88 30 01 FF"),
        ("2", V::IfClear { broadcast: true }, "88 01 00 01 FF"),
        ("3", V::IfClear { broadcast: false }, "81 01 00 01 FF"),
        (
            "4",
            V::PanTiltDrive {
                pan: P::Left,
                tilt: T::Stop,
                pan_speed: 0x10,
                tilt_speed: 0x0A,
            },
            "81 01 06 01 10 0A 01 03 FF",
        ),
        (
            "5",
            V::PanTiltDrive {
                pan: P::Right,
                tilt: T::Up,
                pan_speed: 0x18,
                tilt_speed: 0x14,
            },
            "81 01 06 01 18 14 02 01 FF",
        ),
        (
            "6",
            V::PanTiltDrive {
                pan: P::Stop,
                tilt: T::Stop,
                pan_speed: 0x18,
                tilt_speed: 0x14,
            },
            "81 01 06 01 18 14 03 03 FF",
        ),
        (
            "7",
            V::AbsolutePosition {
                pan_speed: 0x18,
                tilt_speed: 0x14,
                pan: -396,
                tilt: 120,
            },
            "81 01 06 02 18 14 0F 0E 07 04 00 00 07 08 FF",
        ),
        (
            "8",
            V::AbsolutePosition {
                pan_speed: 0x18,
                tilt_speed: 0x14,
                pan: -880,
                tilt: -300,
            },
            "81 01 06 02 18 14 0F 0C 09 00 0F 0E 0D 04 FF",
        ),
        (
            "9",
            V::RelativePosition {
                pan_speed: 0x0C,
                tilt_speed: 0x0A,
                pan: 88,
                tilt: 0,
            },
            "81 01 06 03 0C 0A 00 00 05 08 00 00 00 00 FF",
        ),
        ("10", V::Home, "81 01 06 04 FF"),
        ("10b", V::Reset, "81 01 06 05 FF"),
        (
            "11",
            V::LimitSet {
                corner: Corner::UpRight,
                pan: 440,
                tilt: 150,
            },
            "81 01 06 07 00 01 00 01 0B 08 00 00 09 06 FF",
        ),
        (
            "12",
            V::LimitSet {
                corner: Corner::DownLeft,
                pan: -440,
                tilt: -150,
            },
            "81 01 06 07 00 00 0F 0E 04 08 0F 0F 06 0A FF",
        ),
        (
            "13",
            V::LimitClear {
                corner: Corner::DownLeft,
            },
            "81 01 06 07 01 00 07 0F 0F 0F 07 0F 0F 0F FF",
        ),
        ("14", V::Inquiry(Inquiry::PanTiltPosition), "81 09 06 12 FF"),
        ("15", V::Inquiry(Inquiry::PanTiltMaxSpeed), "81 09 06 11 FF"),
        ("16", V::ZoomDirect(0x3FF), "81 01 04 47 00 03 0F 0F FF"),
        ("17", V::Inquiry(Inquiry::ZoomPosition), "81 09 04 47 FF"),
        ("18a", V::ZoomTele(Some(5)), "81 01 04 07 25 FF"),
        ("18b", V::ZoomWide(Some(2)), "81 01 04 07 32 FF"),
        ("18c", V::ZoomStop, "81 01 04 07 00 FF"),
        ("19", V::Power(true), "81 01 04 00 02 FF"),
        ("19b", V::Inquiry(Inquiry::Power), "81 09 04 00 FF"),
        ("22", V::Cancel { socket: 1 }, "81 21 FF"),
        ("23", V::Cancel { socket: 2 }, "81 22 FF"),
        ("ver", V::Inquiry(Inquiry::Version), "81 09 00 02 FF"),
    ];
    for (id, cmd, bytes) in cases {
        let want = hex(bytes);
        assert_eq!(
            cmd.to_frame(1).encode().unwrap(),
            want,
            "vector {id} encode"
        );
        let frame = Frame {
            header: want[0],
            message: want[1..want.len() - 1].to_vec(),
        };
        assert_eq!(V::parse(&frame), Some(cmd), "vector {id} parse");
    }
    // Camera 3 power inquiry (vector 24).
    assert_eq!(
        V::Inquiry(Inquiry::Power).to_frame(3).encode().unwrap(),
        hex("83 09 04 00 FF")
    );
}

#[test]
fn visca_replies_byte_for_byte() {
    let cases: Vec<(u8, Reply, &str)> = vec![
        (0, Reply::AddressSet { next: 2 }, "88 30 02 FF"),
        (0, Reply::IfClearBroadcast, "88 01 00 01 FF"),
        (
            1,
            Reply::Completion {
                socket: 0,
                data: vec![],
            },
            "90 50 FF",
        ),
        (1, Reply::Ack { socket: 1 }, "90 41 FF"),
        (
            1,
            Reply::Completion {
                socket: 1,
                data: vec![],
            },
            "90 51 FF",
        ),
        (
            1,
            Reply::Completion {
                socket: 0,
                data: hex("0F 0C 09 00 00 01 02 0C"),
            },
            "90 50 0F 0C 09 00 00 01 02 0C FF",
        ),
        (
            1,
            Reply::Completion {
                socket: 0,
                data: hex("00 03 07 00 0F 0E 0D 04"),
            },
            "90 50 00 03 07 00 0F 0E 0D 04 FF",
        ),
        (
            1,
            Reply::Completion {
                socket: 0,
                data: vec![0x18, 0x14],
            },
            "90 50 18 14 FF",
        ),
        (
            1,
            Reply::Completion {
                socket: 0,
                data: hex("00 02 00 00"),
            },
            "90 50 00 02 00 00 FF",
        ),
        (
            1,
            Reply::Error {
                socket: 0,
                code: ViscaErrorCode::Syntax,
            },
            "90 60 02 FF",
        ),
        (
            1,
            Reply::Error {
                socket: 0,
                code: ViscaErrorCode::BufferFull,
            },
            "90 60 03 FF",
        ),
        (
            1,
            Reply::Error {
                socket: 1,
                code: ViscaErrorCode::Cancelled,
            },
            "90 61 04 FF",
        ),
        (
            1,
            Reply::Error {
                socket: 2,
                code: ViscaErrorCode::NoSocket,
            },
            "90 62 05 FF",
        ),
        (
            1,
            Reply::Error {
                socket: 1,
                code: ViscaErrorCode::NotExecutable,
            },
            "90 61 41 FF",
        ),
        (
            3,
            Reply::Completion {
                socket: 0,
                data: vec![0x03],
            },
            "B0 50 03 FF",
        ),
        (1, Reply::NetworkChange, "90 38 FF"),
    ];
    for (cam, reply, bytes) in cases {
        let want = hex(bytes);
        assert_eq!(reply.to_frame(cam).encode().unwrap(), want, "{bytes}");
        let frame = Frame {
            header: want[0],
            message: want[1..want.len() - 1].to_vec(),
        };
        assert_eq!(Reply::parse(&frame).unwrap(), (cam, reply), "{bytes}");
    }
}

#[test]
fn visca_unit_conversions() {
    use robot_io::visca::units::*;
    assert_eq!(pan_units(-100.0), Some(-880));
    assert_eq!(pan_units(10.0), Some(88));
    assert_eq!(tilt_units(25.0), Some(300));
    assert_eq!(pan_units(100.2), None);
    assert_eq!(tilt_units(-26.0), None);
    assert_eq!(pan_speed_code(80.0), 0x18);
    assert_eq!(tilt_speed_code(50.0), 0x14);
    assert_eq!(pan_speed_code(1000.0), 0x18);
    assert_eq!(tilt_speed_code(0.1), 1);
    assert!((pan_rate_units(0x18) - 704.0).abs() < 1e-9);
    assert!((tilt_rate_units(0x14) - 600.0).abs() < 1e-9);
}

#[test]
fn other_server_packets() {
    use robot_io::arcos::server::{EncoderPacket, IoPacket};
    let mut enc = (1000i32).to_le_bytes().to_vec();
    enc.extend_from_slice(&(-5i32).to_le_bytes());
    let p = Packet::new(0x90, enc);
    assert_eq!(
        ServerPacket::parse(&p).unwrap(),
        ServerPacket::Encoder(EncoderPacket {
            left: 1000,
            right: -5
        })
    );
    let io = Packet::new(0xF0, vec![2, 0xAA, 0x55, 1, 0x0F, 1, 0x34, 0x12]);
    assert_eq!(
        ServerPacket::parse(&io).unwrap(),
        ServerPacket::Io(IoPacket {
            digital_in: vec![0xAA, 0x55],
            digital_out: vec![0x0F],
            analog: vec![0x1234]
        })
    );
    assert!(ServerPacket::parse(&Packet::new(0xF0, vec![3, 1])).is_err());
    assert!(ServerPacket::parse(&Packet::new(0x90, vec![1, 2, 3])).is_err());
    assert_eq!(
        ServerPacket::parse(&Packet::new(0xFF, vec![])).unwrap(),
        ServerPacket::Reset(0xFF)
    );
    assert_eq!(
        ServerPacket::parse(&Packet::new(0x00, vec![])).unwrap(),
        ServerPacket::SyncEcho(0)
    );
    assert!(matches!(
        ServerPacket::parse(&Packet::new(0x62, vec![1])).unwrap(),
        ServerPacket::Other(_)
    ));
    // A SIP whose sonar count promises more than it carries, or repeats a disc, is rejected.
    let mut sip = Sip::parse(&Packet::decode(&hex(V26)).unwrap())
        .unwrap()
        .to_packet();
    sip.data[18] = 9;
    assert!(Sip::parse(&sip).is_err());
    let mut sip = Sip::parse(&Packet::decode(&hex(V26)).unwrap())
        .unwrap()
        .to_packet();
    sip.data[22] = 3; // second reading's disc := 3, same as the first
    assert!(Sip::parse(&sip).is_err());
}
