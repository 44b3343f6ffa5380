//! The exports the page calls: plain `extern "C"` functions over numbers,
//! with text and pixels passed through buffers that Rust owns.
//!
//! To send text, JavaScript asks for an input buffer of the text's length
//! in bytes ([`arealight_input`]), writes the UTF-8 there, and calls the
//! function with the length. Replies (JSON) are left in the output buffer
//! ([`arealight_output_ptr`], [`arealight_output_len`]), valid until the
//! next call. Pointers are offsets into the module's memory; JavaScript
//! must take fresh views of `memory.buffer` after every call, as the
//! memory may have grown. No function panics on any input: malformed text
//! gives an error reply.
#![allow(unsafe_code)] // `#[no_mangle]` only; there is no `unsafe` block.

use std::cell::RefCell;

use crate::render::{DragMode, Renderer};
use crate::settings::Settings;
use arealight_query::QueryEngine;

/// The module's state: one page, one thread.
#[derive(Default)]
struct App {
    renderer: Option<Renderer>,
    queries: QueryEngine,
    input: Vec<u8>,
    output: Vec<u8>,
}

thread_local! {
    static APP: RefCell<App> = RefCell::new(App::default());
}

impl App {
    /// The renderer, at the default settings until configured.
    fn renderer(&mut self) -> &mut Renderer {
        self.renderer.get_or_insert_with(|| {
            Renderer::new(Settings::default()).expect("the default settings are valid")
        })
    }

    /// The first `len` bytes of the input buffer as text.
    fn input_text(&self, len: usize) -> Result<String, String> {
        let bytes = self.input.get(..len).ok_or_else(|| {
            format!(
                "input of {len} bytes, but only {} were reserved with arealight_input",
                self.input.len()
            )
        })?;
        String::from_utf8(bytes.to_vec()).map_err(|e| format!("input is not UTF-8: {e}"))
    }

    fn reply(&mut self, text: String) {
        self.output = text.into_bytes();
    }
}

fn with_app<T>(f: impl FnOnce(&mut App) -> T) -> T {
    APP.with(|app| f(&mut app.borrow_mut()))
}

/// Reserves an input buffer of `len` bytes and returns where it is.
#[no_mangle]
pub extern "C" fn arealight_input(len: usize) -> *mut u8 {
    with_app(|app| {
        app.input.resize(len, 0);
        app.input.as_mut_ptr()
    })
}

/// Where the last reply starts.
#[no_mangle]
pub extern "C" fn arealight_output_ptr() -> *const u8 {
    with_app(|app| app.output.as_ptr())
}

/// The last reply's length in bytes.
#[no_mangle]
pub extern "C" fn arealight_output_len() -> usize {
    with_app(|app| app.output.len())
}

/// Answers the `arealight query` object in the first `len` input bytes:
/// the reply is `{"diffuse":D,"specular":S}` (returns 0) or
/// `{"error":"..."}` (returns 1).
#[no_mangle]
pub extern "C" fn arealight_shade(len: usize) -> u32 {
    with_app(|app| {
        let reply = match app.input_text(len) {
            Ok(text) => app.queries.shade(&text),
            Err(message) => Err(message),
        };
        let (code, value) = match reply {
            Ok(s) => (
                0,
                serde_json::json!({ "diffuse": s.diffuse, "specular": s.specular }),
            ),
            Err(message) => (1, serde_json::json!({ "error": message })),
        };
        app.reply(value.to_string());
        code
    })
}

/// Switches to the settings JSON in the first `len` input bytes and
/// restarts the frame. Returns 0, or 1 with the reason as the reply (the
/// settings are then unchanged).
#[no_mangle]
pub extern "C" fn arealight_configure(len: usize) -> u32 {
    with_app(|app| {
        let result = app
            .input_text(len)
            .and_then(|text| Settings::from_json(&text).map_err(|e| e.to_string()))
            .and_then(|settings| {
                app.renderer()
                    .configure(settings)
                    .map_err(|e| e.to_string())
            });
        match result {
            Ok(()) => {
                app.reply(String::new());
                0
            }
            Err(message) => {
                app.reply(message);
                1
            }
        }
    })
}

/// Replies with the current settings as JSON.
#[no_mangle]
pub extern "C" fn arealight_settings() {
    with_app(|app| {
        let json = app.renderer().settings().to_json();
        app.reply(json);
    })
}

/// Replies with the default settings as JSON.
#[no_mangle]
pub extern "C" fn arealight_default_settings() {
    with_app(|app| app.reply(Settings::default().to_json()))
}

/// Starts the frame over; with `coarse` ≠ 0 a coarse pass comes first.
#[no_mangle]
pub extern "C" fn arealight_restart(coarse: u32) {
    with_app(|app| app.renderer().restart(coarse != 0))
}

/// Renders more pixels until `shaded` of them have run the kernel (see
/// [`Renderer::step`]); replies with the progress as JSON and returns 1
/// when the frame is done, else 0.
#[no_mangle]
pub extern "C" fn arealight_step(shaded: u32) -> u32 {
    with_app(|app| {
        let progress = app.renderer().step(shaded);
        app.reply(serde_json::to_string(&progress).unwrap_or_default());
        progress.done as u32
    })
}

/// Renders the whole frame at full resolution; replies with the progress.
#[no_mangle]
pub extern "C" fn arealight_render_frame() {
    with_app(|app| {
        let progress = app.renderer().render_frame();
        app.reply(serde_json::to_string(&progress).unwrap_or_default());
    })
}

/// Where the frame's RGBA bytes start.
#[no_mangle]
pub extern "C" fn arealight_pixels() -> *const u8 {
    with_app(|app| app.renderer().rgba().as_ptr())
}

/// The frame's width in pixels (all views).
#[no_mangle]
pub extern "C" fn arealight_width() -> u32 {
    with_app(|app| app.renderer().width())
}

/// The frame's height in pixels.
#[no_mangle]
pub extern "C" fn arealight_height() -> u32 {
    with_app(|app| app.renderer().height())
}

/// Applies a drag from (x0, y0) to (x1, y1), view pixel coordinates, in
/// `mode` 0 move, 1 push, 2 turn, 3 resize. Returns 1 if the light
/// changed (the frame then restarts), 0 if not or for an unknown mode.
#[no_mangle]
pub extern "C" fn arealight_drag(mode: u32, x0: f64, y0: f64, x1: f64, y1: f64) -> u32 {
    let mode = match mode {
        0 => DragMode::Move,
        1 => DragMode::Push,
        2 => DragMode::Turn,
        3 => DragMode::Resize,
        _ => return 0,
    };
    if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) {
        return 0;
    }
    with_app(|app| app.renderer().drag(mode, [x0, y0], [x1, y1]) as u32)
}

/// Scales the light by `factor`; returns 1 if it changed.
#[no_mangle]
pub extern "C" fn arealight_scale_light(factor: f64) -> u32 {
    with_app(|app| app.renderer().scale_light(factor) as u32)
}

/// Replies with the light centre's view pixel coordinates as `[x, y]`, or
/// `null` when it is behind the camera.
#[no_mangle]
pub extern "C" fn arealight_light_on_screen() {
    with_app(|app| {
        let at = app.renderer().light_on_screen();
        app.reply(serde_json::to_string(&at).unwrap_or_default());
    })
}
