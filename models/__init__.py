"""The model files shipped with pbmva-exudyn (TOML, SI units); see docs/model_files.md."""
