//! The preset library: `assets/presets/*.json`, embedded at build time so the binary works
//! from any directory. Each file is a material in the schema of `specula eval`; a test checks
//! every one validates and that the list matches the directory.

use specula_brdf::{MaterialDesc, MaterialError};

/// One preset.
#[derive(Clone, Copy, Debug)]
pub struct Preset {
    /// File stem in `assets/presets/`.
    pub name: &'static str,
    /// Library section shown in the menu.
    pub group: &'static str,
    pub json: &'static str,
}

impl Preset {
    /// The validated material.
    pub fn desc(&self) -> Result<MaterialDesc, MaterialError> {
        MaterialDesc::from_json_str(self.json)
    }
}

macro_rules! preset {
    ($group:literal, $name:literal) => {
        Preset {
            name: $name,
            group: $group,
            json: include_str!(concat!("../../../assets/presets/", $name, ".json")),
        }
    };
}

/// The library, in menu order.
pub const PRESETS: &[Preset] = &[
    preset!("Metals", "gold"),
    preset!("Metals", "silver"),
    preset!("Metals", "copper-brushed"),
    preset!("Metals", "aluminium-rough"),
    preset!("Metals", "chrome-mirror"),
    preset!("Glass", "glass"),
    preset!("Glass", "frosted-glass"),
    preset!("Glass", "water"),
    preset!("Glass", "diamond"),
    preset!("Plastics", "plastic-red-glossy"),
    preset!("Plastics", "plastic-blue-rough"),
    preset!("Rough / smooth", "clay-rough"),
    preset!("Rough / smooth", "chalk-matte"),
];

/// The library's sections, in order.
pub const GROUPS: &[&str] = &["Metals", "Glass", "Plastics", "Rough / smooth"];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_validates_and_the_list_matches_the_directory() {
        for p in PRESETS {
            p.desc().unwrap_or_else(|e| panic!("{}: {e}", p.name));
            assert!(GROUPS.contains(&p.group));
        }
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/presets");
        let mut on_disk: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.ok()?.path();
                (p.extension()? == "json").then(|| p.file_stem()?.to_str().map(String::from))?
            })
            .collect();
        on_disk.sort();
        let mut listed: Vec<String> = PRESETS.iter().map(|p| p.name.to_string()).collect();
        listed.sort();
        assert_eq!(on_disk, listed);
    }
}
