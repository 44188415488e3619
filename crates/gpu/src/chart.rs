//! Stability heatmaps (plotters, SVG).
