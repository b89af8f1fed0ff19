"""The bottom layer for files (private): every stage may use it, it uses no stage.

* results folders written atomically: a run writes into a staging folder next to the target and renames
  it into place only when everything is written, so a failed or killed run never leaves a half-written
  results folder and a re-run never corrupts a finished one (:func:`results_folder`,
  :func:`atomic_write_text`); a folder roadload wrote carries the stamp file :data:`STAMP`, and only
  such a folder (or an empty or new one) may be replaced (:func:`check_results_target`, before computing;
  :func:`prepare_folder` for folders filled in place);
* JSON (:func:`to_jsonable`, :func:`write_json`) and Parquet time histories (:func:`write_parquet`,
  :func:`read_parquet_columns`; a Signal from them is :func:`roadload.signals.read`), and block by block
  (:class:`ParquetSink`: one row group per block);
* the TOML files roadload is driven by (jobs, model files, studies), read once, at the edge
  (:func:`read_toml`): every failure is a roadload error naming the file;
* the one pydantic base of every file schema (:class:`StrictModel`) and the one formatter of its errors
  (:func:`format_validation_error`, :func:`validate_file`);
* interrupts: SIGINT / SIGTERM raised as :class:`roadload.errors.Interrupted` (:func:`handle_signals`),
  compiled loops run where the interrupt reaches them within a fraction of a second (:func:`interruptible`).
"""

from roadload._lazy import lazy_exports

#: where each public name lives; imported on first use, so that the command line's start-up (which installs
#: the interrupt handler from here) does not pay for pydantic, pandas or pyarrow
_HOME = {
    "handle_signals": "_interrupt", "interruptible": "_interrupt", "ParquetSink": "_parquet",
    **dict.fromkeys(("STAMP", "atomic_write_text", "check_results_target", "prepare_folder", "read_parquet_columns",
                     "results_folder", "stamp", "to_jsonable", "write_json", "write_parquet"), "_results"),
    **dict.fromkeys(("StrictModel", "TrackedTable", "did_you_mean", "format_validation_error", "unknown_keys",
                     "validate_file"), "_schema"),
    "read_toml": "_toml", "tomllib": "_toml",
}

__all__ = [
    "STAMP",
    "ParquetSink",
    "StrictModel",
    "TrackedTable",
    "atomic_write_text",
    "check_results_target",
    "did_you_mean",
    "format_validation_error",
    "handle_signals",
    "interruptible",
    "prepare_folder",
    "read_parquet_columns",
    "read_toml",
    "results_folder",
    "stamp",
    "to_jsonable",
    "tomllib",
    "unknown_keys",
    "validate_file",
    "write_json",
    "write_parquet",
]


__getattr__, __dir__ = lazy_exports(__name__, _HOME, __all__, globals())
