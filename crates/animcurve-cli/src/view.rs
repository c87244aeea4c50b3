//! `animcurve view`: a local web server for the curve viewer and editor.
//!
//! It listens on 127.0.0.1 only, serves the page and the WebAssembly build of the core from
//! inside the binary, hands the page the file's bytes (and a `.gltf`'s buffer files), and
//! writes edits back atomically.
//! Requests must name this server as their `Host` (and, for saves, their `Origin`), so a web
//! page elsewhere cannot reach it through DNS rebinding or a cross-site form. Each request is
//! served on its own thread (at most [`MAX_IN_FLIGHT`] at once), so a client that is slow to
//! send its body blocks nobody else.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tiny_http::{Header, Method, Request, Response, Server};

use crate::commands::CliError;

/// Arguments of `animcurve view`.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    /// The file to view (.anim is editable; BVH, .acz, glTF and .usda are shown read-only;
    /// `walk.glb#Run` picks a glTF's animation).
    file: PathBuf,
    /// A rig for the 3-D stick figure of an .anim: a course skeleton (.skel), or the BVH a
    /// fit came from (its rotation tracks or Euler channels drive the BVH's hierarchy).
    #[arg(long)]
    skel: Option<PathBuf>,
    /// A second clip of the same rig for the mixer panel: blended over the file at a
    /// weight, at the file's phase (read-only); `walk.glb#Run` picks a glTF's animation.
    #[arg(long)]
    blend: Option<PathBuf>,
    /// The port on 127.0.0.1 (0 picks a free one).
    #[arg(long, default_value_t = 0)]
    port: u16,
}

/// The page's files, built into the binary.
const INDEX_HTML: &str = include_str!("../../../viewer/index.html");
const STYLE_CSS: &str = include_str!("../../../viewer/style.css");
/// The page's script modules, in the order their bodies run: each one's top-level names
/// are defined before the last, `app.js`, opens the file (see [`page_script`]).
const MODULES: [(&str, &str); 7] = [
    ("state.js", include_str!("../../../viewer/state.js")),
    ("view.js", include_str!("../../../viewer/view.js")),
    ("panels.js", include_str!("../../../viewer/panels.js")),
    ("play.js", include_str!("../../../viewer/play.js")),
    ("edit.js", include_str!("../../../viewer/edit.js")),
    ("rig.js", include_str!("../../../viewer/rig.js")),
    ("app.js", include_str!("../../../viewer/app.js")),
];

/// The page's modules joined into the one module the page loads as `/app.js`: the imports
/// between them dropped (their top-level names share one scope, as in a single file: each
/// name is defined once across them), `export` taken off, and only `app.js`'s import of
/// the core's WebAssembly kept (it names all the others use). One script rather than seven
/// requests: tiny_http 0.12's thread pool can leave a newly accepted connection unserved
/// while its threads wait on the browser's idle keep-alive connections (pages that never
/// finished loading in the browser tests when the modules were served one by one).
fn page_script() -> String {
    let mut script = String::new();
    for (name, text) in MODULES {
        let mut lines = text.lines();
        while let Some(line) = lines.next() {
            if line.starts_with("import ") {
                let mut statement = line.to_string();
                while !statement.trim_end().ends_with(';') {
                    let Some(next) = lines.next() else { break };
                    statement.push('\n');
                    statement.push_str(next);
                }
                if name == "app.js" && statement.contains("from \"/pkg/") {
                    script.push_str(&statement);
                    script.push('\n');
                }
                continue;
            }
            script.push_str(line.strip_prefix("export ").unwrap_or(line));
            script.push('\n');
        }
    }
    script
}

#[cfg(viewer_wasm)]
const WASM: Option<(&str, &[u8])> = Some((
    include_str!("../../../viewer/pkg/animcurve_wasm.js"),
    include_bytes!("../../../viewer/pkg/animcurve_wasm_bg.wasm"),
));
#[cfg(not(viewer_wasm))]
const WASM: Option<(&str, &[u8])> = None;

/// The largest save accepted (a course file is a few kilobytes; mocap-sized keyframe files a
/// few megabytes).
const SAVE_LIMIT: usize = 256 << 20;

/// Requests served at once. Each has its own thread, so a client that declares a body and
/// sends it slowly (or never) holds only its own; past this many, a request is answered
/// 503 at once instead of waiting behind them.
const MAX_IN_FLIGHT: usize = 32;

/// Counts a request in flight for as long as it lives (also when its handler panics).
struct InFlight(Arc<AtomicUsize>);

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

fn header(name: &str, value: &str) -> Header {
    // Both are ASCII constants or numbers here, which tiny_http always accepts.
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("ASCII header")
}

fn json_reply(status: u16, body: serde_json::Value) -> Response<std::io::Cursor<Vec<u8>>> {
    Response::from_data(body.to_string().into_bytes())
        .with_status_code(status)
        .with_header(header("Content-Type", "application/json"))
        .with_header(header("Cache-Control", "no-store"))
}

fn error_reply(status: u16, text: &str) -> Response<std::io::Cursor<Vec<u8>>> {
    json_reply(status, serde_json::json!({ "ok": false, "error": text }))
}

/// A file the page reads (the viewed file, its rig, the mixer's clip), with what the page
/// needs to read it without a file system.
struct Source {
    /// The file on disk.
    path: PathBuf,
    /// How the page names it: the file's name, with `#animation` when one is picked.
    name: String,
    /// The path as given (with its `#animation`), for the page's label.
    shown: String,
    /// The glTF animation picked (`--blend walk.glb#Run`).
    animation: Option<String>,
    /// A `.gltf`'s separate buffer files, as it names them: the page asks for each by
    /// its index (`/api/<role>/buffer/<i>`) and gives them to the reader.
    buffers: Vec<String>,
}

impl Source {
    /// `given` read as the viewer reads it; `pick` lets `file.glb#Run` name an animation
    /// (as clip arguments do).
    fn new(given: &Path, pick: bool) -> Result<Source, CliError> {
        let (path, animation) = if pick {
            animcurve_io::registry::clip_file(given)
        } else {
            (given.to_path_buf(), None)
        };
        let bytes = animcurve_io::read_bytes(&path)?;
        Ok(Source {
            name: base_name(given),
            shown: given.display().to_string(),
            buffers: animcurve_io::gltf::external_buffer_uris(&bytes),
            path,
            animation,
        })
    }

    /// What the page's session says about it.
    fn describe(&self) -> serde_json::Value {
        serde_json::json!({ "name": self.name, "animation": self.animation, "buffers": self.buffers })
    }

    /// The reply to `/api/<role><rest>`: the file (`rest` empty) or one of its buffers
    /// (`/buffer/<i>`), read now (the file on disk is what is shown).
    fn reply(&self, rest: &str) -> Response<std::io::Cursor<Vec<u8>>> {
        if rest.is_empty() {
            return file_reply(&self.path);
        }
        let index = rest.strip_prefix("/buffer/").and_then(|i| i.parse::<usize>().ok());
        match index.and_then(|i| self.buffers.get(i)) {
            Some(uri) => {
                let folder = self.path.parent().unwrap_or(Path::new(""));
                file_reply(&animcurve_io::gltf::external_buffer_path(folder, uri))
            }
            None if self.buffers.is_empty() => error_reply(404, &format!("{} has no separate buffer files", self.name)),
            None => error_reply(
                404,
                &format!(
                    "{} names {} separate buffer files: /buffer/0 to /buffer/{}",
                    self.name,
                    self.buffers.len(),
                    self.buffers.len() - 1
                ),
            ),
        }
    }
}

fn base_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

struct Session {
    file: Source,
    /// The file's content is `.anim` (whatever its name): only that is saved back.
    editable: bool,
    skel: Option<Source>,
    blend: Option<Source>,
    port: u16,
    /// [`page_script`], joined once.
    script: String,
}

impl Session {
    /// True when the request names this server (loopback, this port).
    fn addressed_to_us(&self, req: &Request, field: &'static str) -> bool {
        let ok = [format!("127.0.0.1:{}", self.port), format!("localhost:{}", self.port)];
        let value = req
            .headers()
            .iter()
            .find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(field))
            .map(|h| h.value.as_str().to_string());
        match (field, value) {
            ("Host", Some(v)) => ok.contains(&v),
            ("Origin", None) => true,
            ("Origin", Some(v)) => ok.iter().any(|o| format!("http://{o}") == v),
            _ => false,
        }
    }

    fn handle(&self, mut req: Request) {
        let reply = if !self.addressed_to_us(&req, "Host") {
            error_reply(403, "this server answers only requests addressed to it on 127.0.0.1")
        } else {
            let url = req.url().split('?').next().unwrap_or("").to_string();
            match (req.method(), url.as_str()) {
                (Method::Get, "/" | "/index.html") => asset(INDEX_HTML.as_bytes(), "text/html; charset=utf-8"),
                (Method::Get, "/app.js") => asset(self.script.as_bytes(), "text/javascript; charset=utf-8"),
                (Method::Get, "/style.css") => asset(STYLE_CSS.as_bytes(), "text/css; charset=utf-8"),
                (Method::Get, "/pkg/animcurve_wasm.js") => match WASM {
                    Some((js, _)) => asset(js.as_bytes(), "text/javascript; charset=utf-8"),
                    None => missing_wasm(),
                },
                (Method::Get, "/pkg/animcurve_wasm_bg.wasm") => match WASM {
                    Some((_, wasm)) => asset(wasm, "application/wasm"),
                    None => missing_wasm(),
                },
                (Method::Get, "/api/session") => json_reply(
                    200,
                    serde_json::json!({
                        "ok": true,
                        "file": self.file.name,
                        "path": self.file.shown,
                        "skel": self.skel.as_ref().map(|s| &s.name),
                        "blend": self.blend.as_ref().map(|b| &b.name),
                        "editable": self.editable,
                        "sources": {
                            "file": self.file.describe(),
                            "skel": self.skel.as_ref().map(Source::describe),
                            "blend": self.blend.as_ref().map(Source::describe),
                        },
                    }),
                ),
                (Method::Post, "/api/save") => {
                    if self.addressed_to_us(&req, "Origin") {
                        self.save(&mut req)
                    } else {
                        error_reply(403, "saves are accepted only from the viewer's own page")
                    }
                }
                (Method::Get, _) => self
                    .source_reply(&url)
                    .unwrap_or_else(|| error_reply(404, &format!("no such page: {url}"))),
                _ => error_reply(405, "only GET, and POST to /api/save"),
            }
        };
        // A browser that went away is not an error worth reporting.
        let _ = req.respond(reply);
    }

    /// `/api/<role>` and `/api/<role>/buffer/<i>` for the file, its rig and its blend.
    fn source_reply(&self, url: &str) -> Option<Response<std::io::Cursor<Vec<u8>>>> {
        let roles: [(&str, Option<&Source>, &str); 3] = [
            ("file", Some(&self.file), ""),
            (
                "skel",
                self.skel.as_ref(),
                "no skeleton: start the viewer with --skel FILE.skel",
            ),
            (
                "blend",
                self.blend.as_ref(),
                "no blend: start the viewer with --blend FILE",
            ),
        ];
        let rest = url.strip_prefix("/api/")?;
        roles.into_iter().find_map(|(role, source, absent)| {
            let rest = rest.strip_prefix(role)?;
            if !(rest.is_empty() || rest.starts_with('/')) {
                return None;
            }
            Some(source.map_or_else(|| error_reply(404, absent), |s| s.reply(rest)))
        })
    }

    fn save(&self, req: &mut Request) -> Response<std::io::Cursor<Vec<u8>>> {
        if !self.editable {
            return error_reply(400, "only .anim files are saved; this one is shown read-only");
        }
        let mut body = Vec::new();
        let read = req.as_reader().take(SAVE_LIMIT as u64 + 1).read_to_end(&mut body);
        if let Err(e) = read {
            return error_reply(400, &format!("could not read the request: {e}"));
        }
        if body.len() > SAVE_LIMIT {
            return error_reply(413, &format!("the file is larger than {} MiB", SAVE_LIMIT >> 20));
        }
        let Ok(text) = String::from_utf8(body) else {
            return error_reply(400, "the text to save is not UTF-8");
        };
        // Parse before writing: what lands on disk is always a file the loader accepts.
        let name = self.file.name.clone();
        if let Err(e) = animcurve_io::anim::parse(&name, &text) {
            return error_reply(400, &format!("not saved, the text does not parse: {e}"));
        }
        match animcurve_io::write_atomic(&self.file.path, text.as_bytes()) {
            Ok(()) => {
                println!("animcurve view: saved {}", self.file.path.display());
                json_reply(200, serde_json::json!({ "ok": true, "bytes": text.len() }))
            }
            Err(e) => {
                eprintln!("animcurve view: save failed: {e}");
                error_reply(500, &e.to_string())
            }
        }
    }
}

fn asset(bytes: &[u8], kind: &str) -> Response<std::io::Cursor<Vec<u8>>> {
    Response::from_data(bytes.to_vec())
        .with_header(header("Content-Type", kind))
        .with_header(header("Cache-Control", "no-cache"))
}

fn missing_wasm() -> Response<std::io::Cursor<Vec<u8>>> {
    error_reply(
        503,
        "this animcurve was built without the viewer's WebAssembly: run `make viewer`, then rebuild",
    )
}

fn file_reply(path: &Path) -> Response<std::io::Cursor<Vec<u8>>> {
    match animcurve_io::read_bytes(path) {
        Ok(bytes) => Response::from_data(bytes)
            .with_header(header("Content-Type", "application/octet-stream"))
            .with_header(header("Cache-Control", "no-store")),
        Err(e) => error_reply(500, &e.to_string()),
    }
}

/// `animcurve view FILE [--skel SKEL] [--port N]`: serve until Ctrl-C.
pub fn view(args: &ViewArgs) -> Result<(), CliError> {
    // Refuse a bad file now, in the terminal, rather than later in the page.
    let file = Source::new(&args.file, true)?;
    let loaded = animcurve_io::registry::load(&file.path)?;
    loaded.clip_named(&file.path.display().to_string(), file.animation.as_deref())?;
    if let Some(skel) = &args.skel {
        animcurve_io::registry::load_rig(skel)?;
    }
    if let Some(blend) = &args.blend {
        animcurve_io::registry::load_clip(blend)?;
    }
    let skel = args.skel.as_deref().map(|p| Source::new(p, false)).transpose()?;
    let blend = args.blend.as_deref().map(|p| Source::new(p, true)).transpose()?;
    if WASM.is_none() {
        return Err(CliError::Message(
            "this animcurve was built without the viewer's WebAssembly: run `make viewer`, then rebuild".into(),
        ));
    }
    let server = Server::http(("127.0.0.1", args.port))
        .map_err(|e| CliError::Message(format!("cannot listen on 127.0.0.1:{}: {e}", args.port)))?;
    let port = server
        .server_addr()
        .to_ip()
        .map(|a| a.port())
        .ok_or_else(|| CliError::Message("the server has no IP address".into()))?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| CliError::Message(format!("cannot catch Ctrl-C: {e}")))?;
    let session = Arc::new(Session {
        file,
        editable: loaded.format() == animcurve_io::registry::Format::Anim,
        skel,
        blend,
        port,
        script: page_script(),
    });
    let in_flight = Arc::new(AtomicUsize::new(0));
    println!(
        "animcurve view: {} at http://127.0.0.1:{port}/ (Ctrl-C to stop)",
        args.file.display()
    );
    while !stop.load(Ordering::SeqCst) {
        match server.recv_timeout(Duration::from_millis(100)) {
            Ok(Some(req)) => {
                if in_flight.fetch_add(1, Ordering::SeqCst) >= MAX_IN_FLIGHT {
                    in_flight.fetch_sub(1, Ordering::SeqCst);
                    let _ = req.respond(error_reply(503, "busy: too many requests at once; try again"));
                    continue;
                }
                let guard = InFlight(Arc::clone(&in_flight));
                let session = Arc::clone(&session);
                let spawned = std::thread::Builder::new().name("view-request".into()).spawn(move || {
                    let _guard = guard;
                    session.handle(req);
                });
                if let Err(e) = spawned {
                    eprintln!("animcurve view: cannot start a thread for a request: {e}");
                }
            }
            Ok(None) => {}
            Err(e) => return Err(CliError::Message(format!("the server stopped: {e}"))),
        }
    }
    println!("animcurve view: stopped");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names a module's import statements bring in from `source`.
    fn imported_names(text: &str, source: &str) -> Vec<String> {
        let mut names = Vec::new();
        for statement in text.split(';').filter(|s| s.trim_start().starts_with("import ")) {
            if let (Some(open), Some(close)) = (statement.find('{'), statement.find('}')) {
                if statement.contains(source) {
                    names.extend(statement[open + 1..close].split(',').map(|n| n.trim().to_string()));
                }
            }
        }
        names.retain(|n| !n.is_empty());
        names
    }

    #[test]
    fn the_page_script_is_every_module_in_one_scope() {
        let script = page_script();
        // No import between the modules, no export, one import of the core.
        assert!(!script.contains("from \"./"), "an import between modules was left in");
        assert!(!script.lines().any(|l| l.starts_with("export ")));
        assert_eq!(script.matches("from \"/pkg/animcurve_wasm.js\"").count(), 1);
        // Every module's body is there, and every name a module imports from another is
        // defined once at the top level (so the one scope has it, and no name twice).
        let kept = imported_names(MODULES[6].1, "/pkg/");
        for (name, text) in MODULES {
            let body = text.lines().rfind(|l| !l.starts_with("import ")).unwrap_or("");
            assert!(script.contains(body), "{name}'s last line is missing");
            for core_name in imported_names(text, "/pkg/") {
                assert!(
                    kept.contains(&core_name),
                    "{name} uses {core_name}, which app.js does not import"
                );
            }
            for (from, other) in MODULES.iter().filter(|(n, _)| *n != name) {
                for used in imported_names(text, &format!("\"./{from}\"")) {
                    let defined = ["function", "async function", "const", "let"]
                        .iter()
                        .map(|kind| format!("export {kind} {used}"))
                        .filter(|d| other.contains(&format!("{d}(")) || other.contains(&format!("{d} ")))
                        .count();
                    assert_eq!(
                        defined, 1,
                        "{name} imports {used} from {from}, which exports it {defined} times"
                    );
                }
            }
        }
    }
}
