"""Reports: Tables II-VI rendered with the paper beside them, the paper's claims checked, the
FOGL summary, and figures (learning curves, heatmaps, grasp overlays, contact sheets)."""
