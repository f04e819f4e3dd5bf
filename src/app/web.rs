//! The browser build: starts the app on the page's canvas, and gives it the
//! browser's file picker (open a map) and downloads (save a map).

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

use super::QuadplanApp;

/// The files the user picked: (name, bytes) each, or why they could not be read.
pub type PickedFile = Rc<RefCell<Option<Result<Vec<(String, Vec<u8>)>, String>>>>;

/// Starts the app on the canvas with id `quadplan_canvas`.
pub fn start() {
    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    wasm_bindgen_futures::spawn_local(async {
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            log::error!("quadplan: no document");
            return;
        };
        let Some(canvas) = document
            .get_element_by_id("quadplan_canvas")
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            log::error!("quadplan: no <canvas id=\"quadplan_canvas\"> in the page");
            return;
        };
        let mut options = eframe::WebOptions::default();
        // `?webgl` forces WebGL2 (headless Chromium's WebGPU shows a blank canvas).
        if query_has("webgl")
            && let eframe::egui_wgpu::WgpuSetup::CreateNew(setup) = &mut options.wgpu_options.wgpu_setup
        {
            setup.instance_descriptor.backends = eframe::wgpu::Backends::GL;
        }
        let result = eframe::WebRunner::new()
            .start(canvas, options, Box::new(|cc| Ok(Box::new(QuadplanApp::new(cc)))))
            .await;
        if let Err(e) = result {
            log::error!("quadplan: the app failed to start: {e:?}");
            set_status(&format!("failed to start: {e:?}"));
        }
    });
}

/// Applies the page's query options (see [`QuadplanApp::new`]) to the new app.
pub fn apply_page_query(app: &mut QuadplanApp) {
    if let Some(pace) = query_value("pace").and_then(|v| v.parse().ok()) {
        app.session.settings.pace_ms = pace;
    }
    match query_value("tab").map(|name| super::BottomTab::from_name(&name)) {
        Some(Ok(tab)) => app.bottom_tab = tab,
        Some(Err(e)) => log::error!("quadplan: ?tab: {e}"),
        None => {}
    }
    if let Some(speed) = query_value("speed").and_then(|v| v.parse::<f64>().ok()) {
        app.playback.speed = speed.clamp(0.25, 64.0);
    }
    if let Some(name) = query_value("site")
        && let Err(e) = app.open_site(&name)
    {
        log::error!("quadplan: ?site={name}: {e}");
    }
    if query_has("live-demo") {
        // The shipped live flight (obstacle 1 dragged onto the path), flown live.
        match crate::sim::replan::live::LiveScenario::parse(include_str!("../../maps/live/map1-drag.toml")) {
            Ok(s) => app.replay_live(s, "map1-drag (live flight)"),
            Err(e) => log::error!("quadplan: the live demo: {e}"),
        }
    }
}

/// Writes `text` into the page's `#quadplan_status` element (read by the browser test).
pub fn set_status(text: &str) {
    if let Some(el) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id("quadplan_status"))
    {
        el.set_text_content(Some(text));
    }
}

/// The page's query string has `key` (e.g. `?autoplan`).
pub fn query_has(key: &str) -> bool {
    query_pairs().iter().any(|(k, _)| k == key)
}

/// The value of `key=value` in the page's query string.
pub fn query_value(key: &str) -> Option<String> {
    query_pairs().into_iter().find(|(k, _)| k == key).map(|(_, v)| v)
}

fn query_pairs() -> Vec<(String, String)> {
    let q = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .unwrap_or_default();
    q.trim_start_matches('?')
        .split('&')
        .filter(|kv| !kv.is_empty())
        .map(|kv| {
            let mut it = kv.splitn(2, '=');
            (it.next().unwrap_or("").to_string(), it.next().unwrap_or("").to_string())
        })
        .collect()
}

/// Opens the browser's file picker for a map and, beside it, its
/// terrain's image; the chosen files' bytes land in `slot`.
pub fn pick_file(slot: PickedFile) {
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let Ok(input) = document
        .create_element("input")
        .map(|e| e.unchecked_into::<web_sys::HtmlInputElement>())
    else {
        return;
    };
    input.set_type("file");
    input.set_multiple(true);
    input.set_accept(".toml,.png,.tif,.tiff,text/plain,image/png,image/tiff");
    let picked = input.clone();
    let on_change = Closure::once(move || {
        let Some(list) = picked.files() else {
            return;
        };
        let files: Vec<web_sys::File> = (0..list.length()).filter_map(|i| list.get(i)).collect();
        wasm_bindgen_futures::spawn_local(async move {
            let mut read = Vec::with_capacity(files.len());
            for file in files {
                let name = file.name();
                let Ok(buffer) = wasm_bindgen_futures::JsFuture::from(file.array_buffer()).await else {
                    *slot.borrow_mut() = Some(Err(format!("Cannot read {name}")));
                    return;
                };
                read.push((name, js_sys::Uint8Array::new(&buffer).to_vec()));
            }
            *slot.borrow_mut() = Some(Ok(read));
        });
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    on_change.forget();
    input.click();
}

/// Offers `bytes` as a download named `name` of MIME type `mime`.
pub fn download(name: &str, bytes: &[u8], mime: &str) -> Result<(), String> {
    let err = |e: JsValue| format!("download failed: {e:?}");
    let document = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &opts).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = document.create_element("a").map_err(err)?.unchecked_into();
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(err)?;
    Ok(())
}
