"""Writers and readers of the explorer's files, with their format version and layout."""

from .layout import FORMAT_VERSION
from .parquet import atomic_write_table, read_table, result_table

__all__ = ["FORMAT_VERSION", "atomic_write_table", "read_table", "result_table"]
