//! `animcurve view`'s server against a slow client: one that declares a body and never
//! sends it once froze the page for everyone.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Start the viewer on a copy of the walker; `None` (with the reason printed) when this
/// binary was built without the page's WebAssembly (`make viewer` first).
fn start(dir: &std::path::Path) -> Option<(Server, u16)> {
    let file = dir.join("walker.anim");
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/walker.anim"),
        &file,
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_animcurve"))
        .args(["view", &file.display().to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    if line.is_empty() {
        let mut err = String::new();
        child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
        let _ = child.wait();
        assert!(err.contains("without the viewer's WebAssembly"), "{err}");
        println!("SKIP: {}", err.trim());
        return None;
    }
    let port: u16 = line
        .split("http://127.0.0.1:")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no URL in {line:?}"));
    Some((Server(child), port))
}

fn get(port: u16, path: &str) -> String {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).expect("an answer within 10 s");
    out
}

#[test]
fn a_client_that_never_sends_its_body_blocks_nobody() {
    let dir = tempfile::tempdir().unwrap();
    let Some((_server, port)) = start(dir.path()) else {
        return;
    };
    // Three saves that promise a megabyte and send ten bytes.
    let stalled: Vec<TcpStream> = (0..3)
        .map(|_| {
            let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
            write!(
                s,
                "POST /api/save HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nOrigin: http://127.0.0.1:{port}\r\nContent-Length: 1000000\r\n\r\nanimation "
            )
            .unwrap();
            s
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let reply = get(port, "/api/session");
    assert!(reply.starts_with("HTTP/1.1 200"), "{reply}");
    assert!(reply.contains("\"editable\":true"), "{reply}");
    // The Host check still holds for every request.
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(
        s,
        "GET /api/file HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut out = String::new();
    s.read_to_string(&mut out).unwrap();
    assert!(out.starts_with("HTTP/1.1 403"), "{out}");
    drop(stalled);
    // The file was not touched by the stalled saves.
    let now = std::fs::read(dir.path().join("walker.anim")).unwrap();
    let was = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../testdata/walker.anim")).unwrap();
    assert_eq!(now, was);
}
