//! The panel's file row: open and save a map file natively (with an
//! overwrite prompt and atomic writes), or pick and download one in the
//! browser (a map with its terrain's image, chosen together). A bad file
//! leaves the map on screen as it was.

#[cfg(not(target_arch = "wasm32"))]
use std::path::PathBuf;

#[cfg(not(target_arch = "wasm32"))]
use eframe::egui;

use super::QuadplanApp;
use crate::planning::Map;
use crate::world::TerrainFiles;

/// The map among files the user chose together (the browser's picker):
/// the one `.toml` file, read and validated, its terrain's image read from
/// the others by file name; its name with it, or why not, for the panel.
/// (The browser build calls it; the native one only tests it.)
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub fn map_of_chosen_files(files: &[(String, Vec<u8>)], uav_radius_m: f64) -> Result<(String, Map), String> {
    let maps: Vec<&(String, Vec<u8>)> = files
        .iter()
        .filter(|(n, _)| n.to_lowercase().ends_with(".toml"))
        .collect();
    let [(name, bytes)] = maps.as_slice() else {
        return Err(format!(
            "Cannot open: choose one map file (.toml), with its terrain's image if it has one; {} were chosen",
            maps.len()
        ));
    };
    let text = std::str::from_utf8(bytes).map_err(|_| format!("Cannot open {name}: not UTF-8 text"))?;
    let others: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), b.as_slice())).collect();
    Map::parse_from(text, TerrainFiles::Chosen(&others))
        .and_then(|m| m.validate(uav_radius_m).map(|()| m))
        .map(|m| (name.clone(), m))
        .map_err(|e| format!("Cannot open {name}: {e}"))
}

impl QuadplanApp {
    #[cfg(not(target_arch = "wasm32"))]
    pub(super) fn file_row(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let label = ui.label("File");
            ui.text_edit_singleline(&mut self.file_path)
                .labelled_by(label.id)
                .on_hover_text("Map file to open or save (TOML, see maps/README.md)");
        });
        ui.horizontal(|ui| {
            if ui.button("Open").clicked() {
                self.open_file();
            }
            if ui.button("Save").clicked() {
                self.save_file(None);
            }
        });
        if let Some(path) = self.overwrite_pending.clone() {
            ui.colored_label(
                egui::Color32::from_rgb(180, 90, 0),
                format!("{} exists. Overwrite it?", path.display()),
            );
            ui.horizontal(|ui| {
                if ui.button("Overwrite").clicked() {
                    // The file named in the prompt, whatever the field says now.
                    self.save_file(Some(path.clone()));
                }
                if ui.button("Cancel").clicked() {
                    self.overwrite_pending = None;
                }
            });
        }
    }

    #[cfg(target_arch = "wasm32")]
    pub(super) fn download_map(&mut self) {
        let name = format!("{}.toml", self.session.map.name.to_lowercase().replace(' ', "_"));
        self.file_message = Some(match self.session.map.to_toml() {
            Ok(text) => match super::web::download(&name, text.as_bytes(), "application/toml") {
                Ok(()) => format!("Downloaded {name}"),
                Err(e) => e,
            },
            Err(e) => format!("Cannot save: {e}"),
        });
    }

    /// Files chosen in the browser's picker: load the map among them, its
    /// terrain from the others (the map on screen stays if they are bad).
    #[cfg(target_arch = "wasm32")]
    pub(super) fn take_picked_file(&mut self) {
        let Some(picked) = self.picked.borrow_mut().take() else {
            return;
        };
        match picked.and_then(|files| map_of_chosen_files(&files, self.session.vehicle.uav_radius_m())) {
            Ok((name, m)) => {
                self.file_message = Some(format!("Opened {name}"));
                self.set_map(m, name);
            }
            Err(e) => self.file_message = Some(e),
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn open_file(&mut self) {
        let path = PathBuf::from(self.file_path.trim());
        match Map::load(&path, self.session.vehicle.uav_radius_m()) {
            Ok(m) => {
                self.file_message = Some(format!("Opened {}", path.display()));
                self.set_map(m, path.display().to_string());
            }
            // The map on screen stays as it was.
            Err(e) => self.file_message = Some(format!("Cannot open: {e}")),
        }
    }

    /// Saves to the file field's path, asking first if it exists; with
    /// `confirmed`, to that path (the one the prompt showed). A map that
    /// would not open again (it fails validation) is refused with the reason.
    #[cfg(not(target_arch = "wasm32"))]
    fn save_file(&mut self, confirmed: Option<PathBuf>) {
        let overwrite = confirmed.is_some();
        let path = confirmed.unwrap_or_else(|| PathBuf::from(self.file_path.trim()));
        if path.as_os_str().is_empty() {
            self.file_message = Some("Cannot save: type a file name first".into());
            return;
        }
        if let Err(e) = self.session.map.validate(self.session.vehicle.uav_radius_m()) {
            self.overwrite_pending = None;
            self.file_message = Some(format!("Cannot save: the map is not valid ({e}); undo or fix it first"));
            return;
        }
        if path.exists() && !overwrite {
            self.overwrite_pending = Some(path);
            return;
        }
        self.overwrite_pending = None;
        let text = match self.session.map.to_toml() {
            Ok(t) => t,
            Err(e) => {
                self.file_message = Some(format!("Cannot save: {e}"));
                return;
            }
        };
        self.file_message = Some(match crate::fsio::write_atomic(&path, text.as_bytes()) {
            Ok(()) => format!("Saved {}", path.display()),
            Err(e) => format!("Cannot save {}: {e}", path.display()),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hillside() -> (String, Vec<u8>) {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/sites/");
        (
            "hillside.toml".into(),
            std::fs::read(format!("{dir}hillside.toml")).unwrap(),
        )
    }

    fn png() -> (String, Vec<u8>) {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/sites/terrain/hillside.png");
        ("hillside.png".into(), std::fs::read(path).unwrap())
    }

    #[test]
    fn a_map_chosen_with_its_terrain_image_opens_as_from_its_folder() {
        let r = 0.377;
        let (name, map) = map_of_chosen_files(&[png(), hillside()], r).unwrap();
        let from_disk = Map::load(std::path::Path::new("maps/sites/hillside.toml"), r).unwrap();
        assert_eq!((name.as_str(), map), ("hillside.toml", from_disk));
    }

    #[test]
    fn a_missing_image_or_no_single_map_is_refused_with_the_cause() {
        let r = 0.377;
        let e = map_of_chosen_files(&[hillside()], r).unwrap_err();
        assert!(
            e.contains("terrain.png") && e.contains("choose hillside.png together"),
            "{e}"
        );
        let e = map_of_chosen_files(&[png()], r).unwrap_err();
        assert!(e.contains("0 were chosen"), "{e}");
        let e = map_of_chosen_files(&[hillside(), hillside()], r).unwrap_err();
        assert!(e.contains("2 were chosen"), "{e}");
        let bad = ("bad.toml".to_string(), vec![0xff, 0xfe]);
        assert!(map_of_chosen_files(&[bad], r).unwrap_err().contains("not UTF-8"));
    }
}
