"""Reader of the project's QP dump (docs/qp-dump.md), with numpy and the standard library only.

    meta, records = read("DIR/qp.dump")

`meta` is the run's JSON metadata (a dict); each record is a dict with the fields of docs/qp-dump.md, the
matrices dense numpy arrays (H full, mirrored from its stored lower triangle).
"""

import json
import struct
import zlib

import numpy as np

FILE_MAGIC = b"MRQPDUMP"
RECORD_MAGIC = b"QPRC"
VERSION = 1
STATUS = ["solved", "almost_solved", "primal_infeasible", "dual_infeasible", "max_iterations", "max_time",
          "numerical_error", "invalid_input"]


class DumpError(Exception):
    pass


class _Cursor:
    def __init__(self, body):
        self.b = body
        self.at = 0

    def take(self, k):
        if self.at + k > len(self.b):
            raise DumpError("field runs past the record's end")
        s = self.b[self.at:self.at + k]
        self.at += k
        return s

    def u8(self):
        return self.take(1)[0]

    def u32(self):
        return struct.unpack("<I", self.take(4))[0]

    def u64(self):
        return struct.unpack("<Q", self.take(8))[0]

    def f64(self):
        return struct.unpack("<d", self.take(8))[0]

    def u32s(self, k):
        return np.frombuffer(self.take(4 * k), dtype="<u4").astype(np.int64)

    def f64s(self, k):
        return np.frombuffer(self.take(8 * k), dtype="<f8").copy()

    def csc(self, rows, cols, lower=False):
        nnz = self.u32()
        ptr = self.u32s(cols + 1)
        row = self.u32s(nnz)
        val = self.f64s(nnz)
        m = np.zeros((rows, cols))
        col = np.repeat(np.arange(cols), np.diff(ptr))
        m[row, col] = val
        if lower:
            m[col, row] = val
        return m


def parse_record(body):
    c = _Cursor(body)
    r = {"tick": c.u64(), "time_s": c.f64(), "stage": ["main", "first"][c.u8()], "status": STATUS[c.u8()]}
    c.take(2)
    r["iterations"] = c.u32()
    r["solve_time_ns"] = c.u64()
    r["objective"], r["primal_residual"], r["dual_residual"] = c.f64(), c.f64(), c.f64()
    n, m_eq, m_in, m_soc, p = (c.u32() for _ in range(5))
    r.update(n=n, m_eq=m_eq, m_in=m_in, m_soc=m_soc)
    r["cones"] = [int(k) for k in c.u32s(p)]
    r["H"] = c.csc(n, n, lower=True)
    r["g"] = c.f64s(n)
    r["A_eq"] = c.csc(m_eq, n)
    r["b_eq"] = c.f64s(m_eq)
    r["C"] = c.csc(m_in, n)
    r["l"], r["u"] = c.f64s(m_in), c.f64s(m_in)
    r["lb"], r["ub"] = c.f64s(n), c.f64s(n)
    r["D"] = c.csc(m_soc, n)
    r["e"] = c.f64s(m_soc)
    r["x"] = c.f64s(n)
    r["y"], r["z"], r["w"], r["lambda"] = c.f64s(m_eq), c.f64s(m_in), c.f64s(n), c.f64s(m_soc)
    k = c.u32()
    ws = c.u32s(2 * k).reshape(k, 2)
    r["working_set"] = [(int(i), ["lower", "upper", "equal"][int(s)]) for i, s in ws]
    contacts = []
    for _ in range(c.u32()):
        name = c.take(c.u32()).decode("utf-8")
        offset, size, points, active = c.u32(), c.u32(), c.u32(), c.u32()
        fmap = c.f64s(3 * size).reshape(size, 3)
        contacts.append(dict(name=name, offset=offset, size=size, points=points, active=bool(active),
                             force_map=fmap))
    r["contacts"] = contacts
    if c.at != len(body):
        raise DumpError("bytes after the last field")
    return r


def point_forces(contact, x):
    """The contact's point forces (points x 3, N, world axes) of the solution x."""
    lam = np.asarray(x)[contact["offset"]:contact["offset"] + contact["size"]]
    return (lam[:, None] * contact["force_map"]).reshape(contact["points"], -1, 3).sum(axis=1)


def iter_records(path):
    """(meta, generator of records) of the dump at `path`; errors name the file, the record and the tick."""
    f = open(path, "rb")
    head = f.read(16)
    if len(head) < 16 or head[:8] != FILE_MAGIC:
        raise DumpError(f"{path}: not a QP dump")
    version, meta_len = struct.unpack("<II", head[8:])
    if version != VERSION:
        raise DumpError(f"{path}: version {version}, this reader reads {VERSION}")
    meta = f.read(meta_len)
    (crc,) = struct.unpack("<I", f.read(4))
    if zlib.crc32(meta) != crc:
        raise DumpError(f"{path}: metadata checksum")
    meta = json.loads(meta.decode("utf-8")) if meta else {}

    def gen():
        i = 0
        with f:
            while True:
                h = f.read(8)
                if not h:
                    return
                if len(h) < 8 or h[:4] != RECORD_MAGIC:
                    raise DumpError(f"{path}: record {i} truncated or corrupted")
                (n,) = struct.unpack("<I", h[4:])
                body = f.read(n + 4)
                tick = struct.unpack("<Q", body[:8])[0] if len(body) >= 8 else None
                if len(body) < n + 4:
                    raise DumpError(f"{path}: truncated in record {i} (tick {tick})")
                if zlib.crc32(body[:n]) != struct.unpack("<I", body[n:])[0]:
                    raise DumpError(f"{path}: record {i} (tick {tick}) is corrupted (checksum)")
                yield parse_record(body[:n])
                i += 1

    return meta, gen()


def read(path):
    """(meta, list of records) of the dump at `path`."""
    meta, g = iter_records(path)
    return meta, list(g)
