"""Figures (matplotlib), Meshcat animations and renders, and the live explorer's page (Bokeh beside Meshcat)."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".animation": ["MeshcatRecording", "record_gait_html", "shape_points"],
    ".explorer": ["Explorer", "dragged", "modulated"],
    ".explorer_fields": ["ShapePlane", "field_grid", "plane_choices", "shape_plane"],
    ".explorer_readouts": ["frame_readout"],
    ".explorer_server": ["ExplorerServer"],
    ".headless_browser": ["HeadlessBrowser", "find_chromium", "free_port", "js_click_button", "js_has_controls"],
    ".plan_figures": ["plot_plan"],
    ".rotation_figures": ["orientation_coords", "plot_rotation_plan"],
    ".plotting": ["chain_outline", "plot_connection_ccf", "plot_subspace"],
    ".posed_robot": ["PosedRobot"],
    ".robot_renders": ["VIEW_AXES", "chromium_available", "render_views", "segment_transform", "send_shapes", "view_box"],
})
