"""The model files shipped with pbmva-exudyn (TOML, SI units); see README "Model files"."""
