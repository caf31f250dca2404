//! VISCA over IP (VISCA.md §7): the emulator's UDP endpoint byte by byte (vectors 25–27,
//! sequence rules), and our `udp://` client driving it.

use crate::common::hex;
use robot_io::sim::Evid30Emulator;
use robot_io::visca::Evid30;
use std::net::UdpSocket;
use std::time::Duration;

fn camera() -> (Evid30Emulator, UdpSocket) {
    let emu = Evid30Emulator::serve_udp("127.0.0.1:0", Default::default()).unwrap();
    let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
    sock.connect(emu.address().trim_start_matches("udp://"))
        .unwrap();
    sock.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    (emu, sock)
}

fn exchange(sock: &UdpSocket, datagram: &str, replies: usize) -> Vec<Vec<u8>> {
    sock.send(&hex(datagram)).unwrap();
    (0..replies)
        .map(|_| {
            let mut buf = [0u8; 64];
            let n = sock.recv(&mut buf).expect("a reply datagram");
            buf[..n].to_vec()
        })
        .collect()
}

#[test]
fn emulator_answers_the_vectors_of_visca_md() {
    let (emu, sock) = camera();
    assert!(emu.address().starts_with("udp://127.0.0.1:"));
    // Vector 27: control RESET and its acknowledge.
    assert_eq!(
        exchange(&sock, "02 00 00 01 00 00 00 00 01", 1),
        vec![hex("02 01 00 01 00 00 00 00 01")]
    );
    // Vector 25: Home at home: ACK and Completion, both echoing sequence 0x2A.
    assert_eq!(
        exchange(&sock, "01 00 00 05 00 00 00 2A 81 01 06 04 FF", 2),
        vec![
            hex("01 11 00 03 00 00 00 2A 90 41 FF"),
            hex("01 11 00 03 00 00 00 2A 90 51 FF")
        ]
    );
    // Vector 26: position inquiry.
    assert_eq!(
        exchange(&sock, "01 10 00 05 00 00 00 2B 81 09 06 12 FF", 1),
        vec![hex(
            "01 11 00 0B 00 00 00 2B 90 50 00 00 00 00 00 00 00 00 FF"
        )]
    );
    // Inquiries sent as type 01 00 (as the visca-over-ip package does) are answered too.
    assert_eq!(
        exchange(&sock, "01 00 00 05 00 00 00 2C 81 09 04 00 FF", 1),
        vec![hex("01 11 00 04 00 00 00 2C 90 50 02 FF")]
    );
}

#[test]
fn sequence_rules() {
    let (_emu, sock) = camera();
    exchange(&sock, "02 00 00 01 00 00 00 00 01", 1);
    // A slow move (seq 5) completes later with its own sequence number, even after a newer
    // inquiry (seq 6) was answered.
    let ack = exchange(
        &sock,
        "01 00 00 0F 00 00 00 05 81 01 06 02 18 14 00 00 05 08 00 00 00 00 FF",
        1,
    );
    assert_eq!(ack, vec![hex("01 11 00 03 00 00 00 05 90 41 FF")]);
    let inq = exchange(&sock, "01 10 00 05 00 00 00 06 81 09 04 00 FF", 1);
    assert_eq!(inq, vec![hex("01 11 00 04 00 00 00 06 90 50 02 FF")]);
    let mut buf = [0u8; 64];
    let n = sock.recv(&mut buf).unwrap();
    assert_eq!(buf[..n], hex("01 11 00 03 00 00 00 05 90 51 FF"));
    // A resend of the command just executed (same sequence number) is not run twice.
    let cmd = "01 00 00 05 00 00 00 07 81 01 06 04 FF";
    assert_eq!(exchange(&sock, cmd, 2).len(), 2);
    assert_eq!(
        exchange(&sock, cmd, 1),
        vec![hex("02 01 00 02 00 00 00 07 0F 01")]
    );
    // A length field that disagrees with the payload, an unknown type: 0F 02.
    assert_eq!(
        exchange(&sock, "01 00 00 09 00 00 00 08 81 01 06 04 FF", 1),
        vec![hex("02 01 00 02 00 00 00 08 0F 02")]
    );
    assert_eq!(
        exchange(&sock, "07 07 00 05 00 00 00 09 81 01 06 04 FF", 1),
        vec![hex("02 01 00 02 00 00 00 09 0F 02")]
    );
    // Runts are dropped; the camera still answers afterwards.
    sock.send(&[0x01, 0x00, 0x00]).unwrap();
    assert_eq!(
        exchange(&sock, "01 10 00 05 00 00 00 0A 81 09 04 00 FF", 1),
        vec![hex("01 11 00 04 00 00 00 0A 90 50 02 FF")]
    );
}

#[test]
fn client_drives_the_camera_over_udp() {
    let emu = Evid30Emulator::serve_udp("127.0.0.1:0", Default::default()).unwrap();
    let mut cam = Evid30::open(&emu.address()).unwrap();
    assert_eq!(cam.cameras_on_chain(), 1);
    cam.pan_tilt_absolute(-30.0, 10.0, Some(40.0)).unwrap();
    let p = cam.position().unwrap();
    assert!(
        (p.pan_deg + 30.0).abs() < 0.2 && (p.tilt_deg - 10.0).abs() < 0.1,
        "{p:?}"
    );
    let t = emu.truth();
    assert!((t.pan_deg + 30.0).abs() < 0.2, "{t:?}");
    cam.zoom_to(600).unwrap();
    assert_eq!(cam.zoom_position().unwrap(), 600);
    // A move in flight is stopped at once (cancel, then Drive Stop).
    let s = cam.start_pan_tilt_absolute(90.0, 0.0, Some(5.0)).unwrap();
    std::thread::sleep(Duration::from_millis(200));
    cam.stop().unwrap();
    assert!(cam.wait_completion(s, Duration::from_millis(100)).is_err());
    let stopped = cam.position().unwrap().pan_deg;
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(cam.position().unwrap().pan_deg, stopped);
    assert_eq!(cam.version().unwrap().1, 0x0402);
    // A second client (a restarting one) resets the sequence and takes over.
    let mut again = Evid30::open(&emu.address()).unwrap();
    again.home().unwrap();
    assert_eq!(again.position_units().unwrap(), (0, 0));
}

#[test]
fn client_reports_a_camera_that_is_not_there() {
    // Nothing listens on this port: the RESET gets no acknowledge (or ICMP refuses it).
    let free = UdpSocket::bind("127.0.0.1:0").unwrap();
    let addr = format!("udp://{}", free.local_addr().unwrap());
    drop(free);
    let e = Evid30::open_with(
        &addr,
        robot_io::Evid30Config {
            reply_timeout: Duration::from_millis(300),
            ..Default::default()
        },
    )
    .unwrap_err();
    let text = e.full_message();
    assert!(text.contains(&addr), "{text}");
}
