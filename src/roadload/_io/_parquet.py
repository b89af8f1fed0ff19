"""Parquet time histories written block by block: one row group per block and signal.

The files read back exactly as :func:`roadload._io.write_parquet`'s (a ``time`` column, one column
per channel, the units and rate in the schema's metadata), so a streamed results folder and an
in-memory one are read by the same code.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


class ParquetSink:
    """Open Parquet writers of a results folder, one per signal, fed block by block.

    Parameters
    ----------
    folder : Path
        The (staging) folder the files go into, ``<name>.parquet``.
    rate : float
        Sample rate of every signal, Hz.
    t0 : float
        Time of sample 0, s.
    float32 : bool
        Store the channels as float32 (half the size; 7 significant digits); time stays float64.
    """

    def __init__(self, folder: str | Path, rate: float, t0: float = 0.0, *, float32: bool = False) -> None:
        self.folder, self.rate, self.t0 = Path(folder), float(rate), float(t0)
        self.dtype = np.float32 if float32 else np.float64
        self._writers: dict = {}

    def open(self, name: str, names, units) -> None:
        """Start ``<name>.parquet`` with the channels ``names`` in ``units``."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        value = pa.float32() if self.dtype == np.float32 else pa.float64()
        schema = pa.schema([("time", pa.float64()), *[(n, value) for n in names]], metadata={
            b"roadload.units": json.dumps(dict(zip(names, units))).encode(),
            b"roadload.rate": repr(self.rate).encode()})
        # no dictionary encoding: measured floats are all distinct, and trying it costs 13x the write
        writer = pq.ParquetWriter(self.folder / f"{name}.parquet", schema, use_dictionary=False)
        self._writers[name] = (writer, schema, tuple(names))

    def write(self, name: str, start: int, data: np.ndarray) -> None:
        """Append rows ``start ..`` of ``data`` (n, channels) as one row group."""
        import pyarrow as pa

        writer, schema, names = self._writers[name]
        time = self.t0 + np.arange(start, start + data.shape[0]) / self.rate
        columns = [pa.array(time)] + [pa.array(np.ascontiguousarray(data[:, i], dtype=self.dtype))
                                      for i in range(len(names))]
        writer.write_table(pa.Table.from_arrays(columns, schema=schema))

    def close(self) -> None:
        """Finish every file (footer written)."""
        for writer, _, _ in self._writers.values():
            writer.close()
        self._writers = {}
