"""Writers and readers of the explorer's files, with their format version."""

from .parquet import FORMAT_VERSION, atomic_write_table, read_table, result_table

__all__ = ["FORMAT_VERSION", "atomic_write_table", "read_table", "result_table"]
