"""Reading input files and writing outputs: atomic writes, size-checked reads, output paths, results with provenance."""

from ..lazy_exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(__name__, {
    ".atomic_files": ["write_atomic", "write_json_atomic", "write_text_atomic"],
    ".input_files": ["MAX_SHAPE_VARIABLES"],
    ".output_paths": ["path_in", "safe_name"],
    ".result_folders": ["publish_folder", "result_folder_lock"],
    ".shipped_results": ["shipped_family", "shipped_gait", "shipped_results_folder"],
    ".results_io": ["PROVENANCE", "git_commit", "save_figure", "sha256", "write_provenance", "write_table"],
})
