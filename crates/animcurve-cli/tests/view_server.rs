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
    start_on(dir, &["walker.anim"])
}

/// Start the viewer on a copy of the first of these fixtures, the others copied beside it.
fn start_on(dir: &std::path::Path, fixtures: &[&str]) -> Option<(Server, u16)> {
    for name in fixtures {
        let from = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../testdata")
            .join(name);
        std::fs::copy(from, dir.join(name)).unwrap();
    }
    let file = dir.join(fixtures[0]);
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
    String::from_utf8_lossy(&get_bytes(port, path)).into_owned()
}

/// The whole reply, headers and body, as bytes.
fn get_bytes(port: u16, path: &str) -> Vec<u8> {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).expect("an answer within 10 s");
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

/// A `.gltf` whose buffer is a separate file: the session names the buffer and the page
/// can fetch it by index (the page has no file system to read it from).
#[test]
fn a_separate_buffer_is_served_beside_its_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let Some((_server, port)) = start_on(dir.path(), &["external_buffer.gltf", "external_buffer.bin"]) else {
        return;
    };
    let session = get(port, "/api/session");
    assert!(
        session
            .contains(r#""file":{"animation":null,"buffers":["external_buffer.bin"],"name":"external_buffer.gltf"}"#),
        "{session}"
    );
    let reply = get_bytes(port, "/api/file/buffer/0");
    let bin = std::fs::read(dir.path().join("external_buffer.bin")).unwrap();
    assert!(reply.starts_with(b"HTTP/1.1 200"));
    assert!(reply.ends_with(&bin), "the buffer's bytes follow the headers");
    for (path, said) in [
        (
            "/api/file/buffer/1",
            "external_buffer.gltf names 1 separate buffer files: /buffer/0 to /buffer/0",
        ),
        (
            "/api/file/buffer/x",
            "external_buffer.gltf names 1 separate buffer files",
        ),
        (
            "/api/skel/buffer/0",
            "no skeleton: start the viewer with --skel FILE.skel",
        ),
        ("/api/files", "no such page: /api/files"),
    ] {
        let reply = get(port, path);
        assert!(
            reply.starts_with("HTTP/1.1 404") && reply.contains(said),
            "{path}: {reply}"
        );
    }
}
