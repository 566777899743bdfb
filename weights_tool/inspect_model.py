"""`inspect MODEL`: architecture, tensor table and checksums of a model file
(docs/model_format.md), read independently of the writer."""

import struct
import zlib

import numpy as np

from . import network as netmod

_DTYPES = {0: ("fp32", "<f4", 4), 1: ("fp16", "<f2", 2), 2: ("bf16", None, 2)}


def read(path):
    """(arch fields or None, {name: float32 ndarray}, header dict); raises ValueError on a file
    that breaks the spec's checksums or bounds."""
    with open(path, "rb") as f:
        buf = f.read()
    if len(buf) < 64 or buf[:8] != b"FRETHAND":
        raise ValueError(f"{path}: not a frethand model file (magic)")
    version, header_size, arch_off, arch_count, table_off, count = struct.unpack_from("<6I", buf, 8)
    payload_off, payload_size, file_size = struct.unpack_from("<3Q", buf, 32)
    payload_crc, meta_crc = struct.unpack_from("<2I", buf, 56)
    if version != 1 or header_size != 64 or file_size != len(buf) or \
            payload_off + payload_size != file_size or table_off + 96 * count > payload_off:
        raise ValueError(f"{path}: bad header")
    payload = buf[payload_off:]
    if zlib.crc32(payload) != payload_crc:
        raise ValueError(f"{path}: payload checksum mismatch")
    if zlib.crc32(buf[:56] + buf[64:payload_off]) != meta_crc:
        raise ValueError(f"{path}: meta checksum mismatch")
    arch = list(struct.unpack_from(f"<{arch_count}I", buf, arch_off)) if arch_count else None
    tensors, table = {}, []
    for i in range(count):
        e = table_off + 96 * i
        name = buf[e:e + 48].rstrip(b"\0").decode("ascii")
        dtype, rank = struct.unpack_from("<2I", buf, e + 48)
        shape = struct.unpack_from("<4I", buf, e + 56)[:rank]
        offset, nbytes = struct.unpack_from("<2Q", buf, e + 72)
        if dtype not in _DTYPES or offset + nbytes > payload_size:
            raise ValueError(f"{path}: bad table entry {name}")
        raw = payload[offset:offset + nbytes]
        if dtype == 2:
            bits = np.frombuffer(raw, "<u2").astype(np.uint32) << 16
            values = bits.view(np.float32)
        else:
            values = np.frombuffer(raw, _DTYPES[dtype][1]).astype(np.float32)
        tensors[name] = values.reshape(shape)
        table.append((name, _DTYPES[dtype][0], shape, offset, nbytes))
    header = {"version": version, "file_size": file_size, "payload_crc32": payload_crc,
              "meta_crc32": meta_crc, "table": table}
    return arch, tensors, header


def describe(path):
    arch, tensors, h = read(path)
    lines = [f"{path}: frethand model file v{h['version']}, {h['file_size']} bytes, "
             f"payload crc32 {h['payload_crc32']:08x}, meta crc32 {h['meta_crc32']:08x}"]
    if arch:
        fields = dict(zip(netmod.ARCH_FIELDS, arch))
        lines.append("architecture: " + ", ".join(f"{k}={v}" for k, v in fields.items()))
        a = netmod.Arch(**fields)
        params = sum(v.size for k, v in tensors.items() if not k.startswith(("norm.", "limits.")))
        lines.append(f"parameters: {params}, multiply-adds per frame: {netmod.multiply_adds(a)}")
    lines.append(f"{len(h['table'])} tensors:")
    for name, dtype, shape, offset, nbytes in h["table"]:
        lines.append(f"  {name:<40} {dtype} {'x'.join(map(str, shape)):<12} "
                     f"@{offset} {nbytes} B")
    return "\n".join(lines)
