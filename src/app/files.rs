//! Saving and opening files, the one difference between the window and the page: natively a
//! file is written (whole or not at all, through [`crate::output::atomic`]) into the save
//! folder; on the web it is offered as a download. A scene is opened by dropping a `.toml` on
//! the app (both), by a path (natively) or by the browser's file picker (web).

/// Saves `bytes` as `name` (a plain file name): natively into `dir`, on the web as a download.
/// Returns what was done, in words, for the status line.
pub(super) fn save(dir: &str, name: &str, mime: &str, bytes: &[u8]) -> Result<String, String> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = mime;
        let dir = if dir.trim().is_empty() { "." } else { dir.trim() };
        let path = std::path::Path::new(dir).join(name);
        crate::output::atomic::write_file(&path, bytes).map_err(|e| e.to_string())?;
        Ok(format!("saved {}", path.display()))
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = dir;
        web::download(name, mime, bytes)?;
        Ok(format!("downloaded {name}"))
    }
}

/// A scene file opened by the user: its name and text.
pub(super) struct Opened {
    /// The file name (`my_scene.toml`).
    pub name: String,
    /// Its text.
    pub text: String,
}

/// Scene files dropped on the app this frame (on the web: dropped or picked in the file dialog,
/// read since the last frame). Unreadable ones are reported as errors.
pub(super) fn opened(ctx: &egui::Context) -> Vec<Result<Opened, String>> {
    let mut out = Vec::new();
    for f in ctx.input(|i| i.raw.dropped_files.clone()) {
        let name =
            f.path().file_name().map_or_else(|| "dropped.toml".to_string(), |n| n.to_string_lossy().into_owned());
        // Natively a bounded read of a regular file (a FIFO would block).
        #[cfg(not(target_arch = "wasm32"))]
        out.push(crate::scene::read_scene_text(f.path()).map(|text| Opened { name, text }).map_err(|e| e.to_string()));
        #[cfg(target_arch = "wasm32")]
        web::read_later(ctx.clone(), f, name);
    }
    #[cfg(target_arch = "wasm32")]
    out.extend(web::take_picked());
    out
}

/// Opens the browser's file picker for a scene (the result arrives through [`opened`]).
#[cfg(target_arch = "wasm32")]
pub(super) fn pick_scene_file(ctx: &egui::Context) {
    if let Err(e) = web::pick(ctx.clone()) {
        log::warn!("cannot open the file picker: {e}");
    }
}

#[cfg(target_arch = "wasm32")]
mod web {
    use super::Opened;
    use std::cell::RefCell;
    use wasm_bindgen::{closure::Closure, JsCast, JsValue};

    thread_local! {
        /// Files picked in the file dialog or dropped, read and waiting for the next frame.
        static PICKED: RefCell<Vec<Result<Opened, String>>> = const { RefCell::new(Vec::new()) };
        /// The last download, for the page's test hook (`window.nhsim.lastDownload()`).
        pub(crate) static LAST_DOWNLOAD: RefCell<Option<(String, Vec<u8>)>> = const { RefCell::new(None) };
    }

    fn js(e: JsValue) -> String {
        e.as_string().unwrap_or_else(|| format!("{e:?}"))
    }

    /// Offers `bytes` as a download called `name`.
    pub(super) fn download(name: &str, mime: &str, bytes: &[u8]) -> Result<(), String> {
        let array = js_sys::Uint8Array::from(bytes);
        let parts = js_sys::Array::of1(&array);
        let opts = web_sys::BlobPropertyBag::new();
        opts.set_type(mime);
        let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &opts).map_err(js)?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
        let document = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
        let a: web_sys::HtmlAnchorElement =
            document.create_element("a").map_err(js)?.dyn_into().map_err(|_| "not an anchor")?;
        a.set_href(&url);
        a.set_download(name);
        a.click();
        let _ = web_sys::Url::revoke_object_url(&url);
        LAST_DOWNLOAD.with(|d| *d.borrow_mut() = Some((name.to_string(), bytes.to_vec())));
        Ok(())
    }

    /// The files read since the last call.
    pub(super) fn take_picked() -> Vec<Result<Opened, String>> {
        PICKED.with(|p| std::mem::take(&mut *p.borrow_mut()))
    }

    /// Reads a dropped file (the browser only reads asynchronously); it arrives through
    /// [`take_picked`].
    pub(super) fn read_later(ctx: egui::Context, f: egui::DroppedFileHandle, name: String) {
        wasm_bindgen_futures::spawn_local(async move {
            let text = f
                .bytes_async()
                .await
                .and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 text".to_string()))
                .map(|text| Opened { name: name.clone(), text })
                .map_err(|e| format!("{name}: {e}"));
            PICKED.with(|p| p.borrow_mut().push(text));
            ctx.request_repaint();
        });
    }

    /// Opens a file picker for `.toml` files; the text of the one picked is queued.
    pub(super) fn pick(ctx: egui::Context) -> Result<(), String> {
        let document = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
        let input: web_sys::HtmlInputElement =
            document.create_element("input").map_err(js)?.dyn_into().map_err(|_| "not an input")?;
        input.set_type("file");
        input.set_accept(".toml,text/plain");
        let picked = input.clone();
        let on_change = Closure::once(move |_: web_sys::Event| {
            let Some(file) = picked.files().and_then(|f| f.get(0)) else { return };
            let name = file.name();
            wasm_bindgen_futures::spawn_local(async move {
                let text = wasm_bindgen_futures::JsFuture::from(file.text()).await;
                let read = text.ok().and_then(|t| t.as_string()).map(|text| Opened { name: name.clone(), text });
                PICKED.with(|p| p.borrow_mut().push(read.ok_or_else(|| format!("{name}: cannot read the file"))));
                ctx.request_repaint();
            });
        });
        input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
        on_change.forget();
        input.click();
        Ok(())
    }
}

#[cfg(target_arch = "wasm32")]
pub(crate) use web::LAST_DOWNLOAD;
