//! Site maps embedded in the program with their terrain files, so that the
//! browser, which has no file system, opens them as the desktop does: the
//! panel's Sites buttons, and `?site=NAME` in the page's address.

use eframe::egui;

use super::QuadplanApp;
use crate::planning::Map;
use crate::world::TerrainFiles;

/// A site map and the files it names.
pub struct EmbeddedSite {
    /// Its name in `?site=` (its file's stem in `maps/sites/`).
    pub name: &'static str,
    /// Its button's text.
    pub label: &'static str,
    text: &'static str,
    files: &'static [(&'static str, &'static [u8])],
}

/// The embedded sites (SPSO's 3.7 MB terrain stays a file).
pub const SITES: [EmbeddedSite; 3] = [
    EmbeddedSite {
        name: "hillside",
        label: "Hillside",
        text: include_str!("../../maps/sites/hillside.toml"),
        files: &[(
            "terrain/hillside.png",
            include_bytes!("../../maps/sites/terrain/hillside.png"),
        )],
    },
    EmbeddedSite {
        name: "school-run",
        label: "School run",
        text: include_str!("../../maps/sites/school-run.toml"),
        files: &[],
    },
    EmbeddedSite {
        name: "depot-yard",
        label: "Depot yard",
        text: include_str!("../../maps/sites/depot-yard.toml"),
        files: &[],
    },
];

impl EmbeddedSite {
    /// The map, read and validated for a vehicle of radius `uav_radius_m`.
    pub fn map(&self, uav_radius_m: f64) -> crate::Result<Map> {
        let map = Map::parse_from(self.text, TerrainFiles::Embedded(self.files))?;
        map.validate(uav_radius_m)?;
        Ok(map)
    }
}

/// The embedded site called `name`.
pub fn site(name: &str) -> Option<&'static EmbeddedSite> {
    SITES.iter().find(|s| s.name == name)
}

impl QuadplanApp {
    /// Opens the embedded site `name`, or says why not.
    pub fn open_site(&mut self, name: &str) -> crate::Result<()> {
        let s = site(name).ok_or_else(|| crate::Error::invalid("site", format!("no embedded site {name}")))?;
        let map = s.map(self.session.vehicle.uav_radius_m())?;
        self.set_map(map, format!("{} (embedded site)", s.label));
        Ok(())
    }

    /// The panel's row of site buttons.
    pub(super) fn sites_row(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Sites");
            for s in &SITES {
                let tip = format!("maps/sites/{}.toml", s.name);
                if ui.button(s.label).on_hover_text(tip).clicked()
                    && let Err(e) = self.open_site(s.name)
                {
                    self.file_message = Some(e.to_string());
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_embedded_site_is_its_file_on_disk() {
        let r = 0.377;
        for s in &SITES {
            let path = format!("{}/maps/sites/{}.toml", env!("CARGO_MANIFEST_DIR"), s.name);
            let on_disk = Map::load(std::path::Path::new(&path), r).unwrap();
            assert_eq!(s.map(r).unwrap(), on_disk, "{}", s.name);
            assert_eq!(on_disk.ground.is_some(), !s.files.is_empty(), "{}", s.name);
        }
        assert!(site("hillside").unwrap().map(r).unwrap().ground.is_some());
        assert!(site("nowhere").is_none());
        // A file the map names but the program does not hold is refused by field.
        let lost = EmbeddedSite { files: &[], ..SITES[0] };
        let err = lost.map(r).unwrap_err().to_string();
        assert!(
            err.contains("terrain.png") && err.contains("not among the files"),
            "{err}"
        );
    }
}
