//! `lucent preview`: the URL comes first on stdout, the page and its stream are served and
//! nothing else (traversal attempts and unknown paths are 404s), the final image is the bytes
//! of `lucent render` at the same settings, saving the scene re-renders it, a scene error
//! arrives as the CLI prints it, a client killed mid-stream harms nothing, and Ctrl-C stops it.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::temp_dir::TempDir;

const LUCENT: &str = env!("CARGO_BIN_EXE_lucent");

/// Small, so each render takes milliseconds; 4 spp so the samples come in several passes.
fn scene(sphere_x: f32) -> String {
    format!(
        "camera: {{ position: [0, -6, 2], look_at: [0, 0, 0.5], up: [0, 0, 1], fov: 40 }}\n\
         image: {{ width: 48, height: 32, spp: 4, background: [0.1, 0.2, 0.5] }}\n\
         lights:\n  - point: {{ position: [3, -3, 5] }}\n\
         objects:\n  - sphere: {{ center: [{sphere_x}, 0, 0.5], radius: 1 }}\n\
         \x20   material: {{ color: [0.9, 0.3, 0.2] }}\n\
         \x20 - plane: {{ normal: [0, 0, 1], distance: -0.5 }}\n"
    )
}

fn scratch(name: &str) -> TempDir {
    let dir = TempDir::new(&format!("preview-{name}"));
    dir.write("scene.yaml", scene(0.0));
    dir
}

/// A running `lucent preview` (killed when dropped) and the address its URL names.
struct Preview {
    child: Child,
    address: String,
}

impl Drop for Preview {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start(dir: &Path) -> Preview {
    let mut child = Command::new(LUCENT)
        .current_dir(dir)
        .args(["preview", "scene.yaml", "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let address = line
        .trim()
        .strip_prefix("http://127.0.0.1:")
        .map(|rest| format!("127.0.0.1:{}", rest.trim_end_matches('/')))
        .unwrap_or_else(|| panic!("the first line is not a loopback URL: {line:?}"));
    Preview { child, address }
}

/// Sends one raw request (the path exactly as written) and returns the status and body.
fn request(address: &str, method: &str, path: &str, body: &str) -> (u16, Vec<u8>) {
    let mut stream = TcpStream::connect(address).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let split = response
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a header");
    let head = String::from_utf8_lossy(&response[..split]).into_owned();
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    (status, response[split + 4..].to_vec())
}

fn get(address: &str, path: &str) -> (u16, Vec<u8>) {
    request(address, "GET", path, "")
}

/// The page's event stream, decoded from its chunks into `data:` payloads.
struct Events {
    reader: BufReader<TcpStream>,
    pending: String,
}

impl Events {
    fn open(address: &str) -> Events {
        let mut stream = TcpStream::connect(address).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(30)))
            .unwrap();
        write!(stream, "GET /events HTTP/1.1\r\nHost: {address}\r\n\r\n").unwrap();
        let mut reader = BufReader::new(stream);
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        assert!(line.contains(" 200 "), "{line}");
        while line != "\r\n" {
            line.clear();
            reader.read_line(&mut line).unwrap();
        }
        Events {
            reader,
            pending: String::new(),
        }
    }

    /// The next event's JSON text.
    fn next(&mut self) -> String {
        loop {
            if let Some(end) = self.pending.find("\n\n") {
                let event: String = self.pending.drain(..end + 2).collect();
                if let Some(data) = event.lines().find_map(|l| l.strip_prefix("data: ")) {
                    return data.to_string();
                }
                continue;
            }
            let mut size = String::new();
            self.reader.read_line(&mut size).unwrap();
            let size = usize::from_str_radix(size.trim(), 16).unwrap();
            let mut chunk = vec![0; size + 2];
            self.reader.read_exact(&mut chunk).unwrap();
            self.pending
                .push_str(&String::from_utf8_lossy(&chunk[..size]));
        }
    }

    /// Waits for an event containing each of `needles` (`&`-separated), for at most `within`.
    fn until(&mut self, needles: &str, within: Duration) -> String {
        let start = Instant::now();
        loop {
            let event = self.next();
            if needles.split('&').all(|n| event.contains(n)) {
                return event;
            }
            assert!(start.elapsed() < within, "no {needles} within {within:?}");
        }
    }
}

fn render(dir: &Path, args: &[&str]) -> Vec<u8> {
    let run = Command::new(LUCENT)
        .current_dir(dir)
        .args(["render", "scene.yaml", "-q", "-o", "reference.png"])
        .args(args)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    std::fs::read(dir.join("reference.png")).unwrap()
}

#[test]
fn serves_its_page_and_nothing_else() {
    let dir = scratch("routes");
    let preview = start(&dir);
    let (status, page) = get(&preview.address, "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("lucent preview"));
    for path in ["/page.js", "/page.css"] {
        assert_eq!(get(&preview.address, path).0, 200, "{path}");
    }
    for path in [
        "/../../etc/passwd",
        "/%2e%2e/Cargo.toml",
        "/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
        "/page.js/../../scene.yaml",
        "/scene.yaml",
        "//etc/passwd",
        "/frame.png/../../../etc/passwd",
        "/nothing",
    ] {
        assert_eq!(get(&preview.address, path).0, 404, "{path}");
    }
    // A page elsewhere that names itself by our address (DNS rebinding) is refused.
    let mut stream = TcpStream::connect(&preview.address).unwrap();
    write!(
        stream,
        "GET / HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    assert!(response.starts_with("HTTP/1.1 403"), "{response}");
}

#[test]
fn the_final_image_is_the_bytes_of_lucent_render_and_a_killed_client_harms_nothing() {
    let dir = scratch("final");
    let preview = start(&dir);
    let mut events = Events::open(&preview.address);
    // The first image is the 1/8-resolution pass: 6 x 4.
    let first = events.until("\"kind\":\"frame\"", Duration::from_secs(20));
    assert!(first.contains("\"width\":6"), "{first}");
    events.until("\"final\":true", Duration::from_secs(30));
    let (status, png) = get(&preview.address, "/frame.png");
    assert_eq!(status, 200);
    assert!(
        png == render(&dir, &[]),
        "the preview's image differs from lucent render's"
    );
    let (status, saved) = get(&preview.address, "/save.png");
    assert_eq!(status, 200);
    assert!(saved == render(&dir, &[]));

    // Path tracing at 8 spp, asked for by the page's controls.
    let mut killed = Events::open(&preview.address);
    killed.next();
    let (status, _) = request(
        &preview.address,
        "POST",
        "/controls",
        r#"{"integrator":"path","spp":8}"#,
    );
    assert_eq!(status, 204);
    // A client that goes away in the middle of the stream.
    drop(killed);
    events.until("\"spp\":8&\"final\":true", Duration::from_secs(60));
    let (_, png) = get(&preview.address, "/frame.png");
    assert!(png == render(&dir, &["--integrator", "path", "--spp", "8"]));
    assert_eq!(get(&preview.address, "/").0, 200);
    let (status, _) = request(&preview.address, "POST", "/controls", r#"{"bogus":1}"#);
    assert!((400..500).contains(&status), "{status}");
}

#[test]
fn saving_the_scene_renders_again_and_errors_arrive_as_the_cli_prints_them() {
    let dir = scratch("reload");
    let preview = start(&dir);
    let mut events = Events::open(&preview.address);
    events.until("\"final\":true", Duration::from_secs(30));
    let (_, before) = get(&preview.address, "/frame.png");

    std::fs::write(dir.join("scene.yaml"), scene(1.0)).unwrap();
    events.until("\"final\":true", Duration::from_secs(5));
    let (_, after) = get(&preview.address, "/frame.png");
    assert!(before != after, "moving the sphere changed nothing");
    assert!(after == render(&dir, &[]));

    let broken = scene(1.0).replace("radius: 1 }", "radius: 1 ");
    std::fs::write(dir.join("scene.yaml"), &broken).unwrap();
    let error = events.until("\"kind\":\"error\"", Duration::from_secs(5));
    let cli = Command::new(LUCENT)
        .current_dir(&dir)
        .args(["render", "scene.yaml", "-q", "-o", "x.png"])
        .output()
        .unwrap();
    let expected = String::from_utf8_lossy(&cli.stderr).trim_end().to_string();
    assert!(expected.contains("scene.yaml:"), "{expected}");
    let message: String = json_string(&error, "message");
    assert_eq!(message, expected);

    std::fs::write(dir.join("scene.yaml"), scene(0.0)).unwrap();
    events.until("\"final\":true", Duration::from_secs(5));
    assert!(get(&preview.address, "/frame.png").1 == before);
}

/// The string value of `key` in a flat JSON object (enough for the events' messages).
fn json_string(json: &str, key: &str) -> String {
    let start = json.find(&format!("\"{key}\":\"")).unwrap() + key.len() + 4;
    let mut out = String::new();
    let mut chars = json[start..].chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => break,
            '\\' => match chars.next() {
                Some('n') => out.push('\n'),
                Some('t') => out.push('\t'),
                Some('u') => {
                    let code: String = chars.by_ref().take(4).collect();
                    out.push(char::from_u32(u32::from_str_radix(&code, 16).unwrap()).unwrap());
                }
                Some(other) => out.push(other),
                None => break,
            },
            c => out.push(c),
        }
    }
    out
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_it_cleanly() {
    let dir = scratch("stop");
    let mut preview = start(&dir);
    assert_eq!(get(&preview.address, "/").0, 200);
    let _listening = Events::open(&preview.address);
    let pid = preview.child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let start = Instant::now();
    loop {
        if let Some(status) = preview.child.try_wait().unwrap() {
            assert!(status.success(), "{status}");
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "still running after Ctrl-C"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn editing_an_included_file_renders_again() {
    let dir = scratch("include");
    let text = scene(0.0).replace(
        "lights:\n  - point: { position: [3, -3, 5] }\n",
        "include: [lights.yaml]\n",
    );
    assert!(text.contains("include"));
    std::fs::write(dir.join("scene.yaml"), text).unwrap();
    std::fs::write(
        dir.join("lights.yaml"),
        "lights: [{ point: { position: [3, -3, 5] } }]\n",
    )
    .unwrap();
    let preview = start(&dir);
    let mut events = Events::open(&preview.address);
    events.until("\"final\":true", Duration::from_secs(30));
    let (_, before) = get(&preview.address, "/frame.png");
    std::fs::write(
        dir.join("lights.yaml"),
        "lights: [{ point: { position: [-3, -3, 5] } }]\n",
    )
    .unwrap();
    events.until("\"final\":true", Duration::from_secs(5));
    let (_, after) = get(&preview.address, "/frame.png");
    assert!(before != after, "moving the light changed nothing");
    assert!(after == render(&dir, &[]));
}
