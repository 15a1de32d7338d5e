#!/usr/bin/env python3
"""What an NVIDIA program binary (RAYMARCH_PROGRAM_BINARY_DIR, glGetProgramBinary) says about
the compiled kernel: the registers a thread, the local memory (spills, run-time indexed
arrays) and the shared memory, read from the ELF images (cubin format) inside it, and the
assembly's TEMP and lmem declarations where the binary holds its text.

    python3 bench/nv_binary.py FILE.bin...

An ELF image's code sections (.text.NAME) carry the register count in the top byte of
sh_info (as cuobjdump reads it); their .nv.info.NAME sections hold attributes, of which this
prints the frame size (local memory a thread) and every other attribute's number and value.
NOTE: not yet run on an NVIDIA binary (written 2026-12-16, when no device call ran); whether
the driver's GL program binary holds such an image at all is what its first run will show.
Tested only on the ELF parsing of a host executable.
"""
import re
import struct
import sys

# .nv.info attribute numbers (EIATTR_*) that this reads by name.
ATTRIBUTES = {0x11: "frame size (bytes of local memory a thread)", 0x12: "min stack size",
              0x23: "max stack size", 0x2F: "register count", 0x1B: "max threads",
              0x05: "max reg count"}


def sections(image):
    """(name, type, info, data) of each section of the ELF64 image."""
    shoff, = struct.unpack_from("<Q", image, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", image, 0x3A)
    headers = []
    for i in range(shnum):
        name, kind, _flags, _addr, offset, size, _link, info = struct.unpack_from(
            "<IIQQQQII", image, shoff + i * shentsize)
        headers.append((name, kind, info, offset, size))
    strings_offset = headers[shstrndx][3]
    out = []
    for name, kind, info, offset, size in headers:
        end = image.index(b"\0", strings_offset + name)
        out.append((image[strings_offset + name:end].decode("ascii", "replace"), kind, info,
                    image[offset:offset + size] if kind != 8 else b"", size))
    return out


def attributes(data):
    """(attribute, value bytes) of a .nv.info section."""
    i = 0
    while i + 4 <= len(data):
        fmt, attr, half = struct.unpack_from("<BBH", data, i)
        if fmt == 0x04:  # EIFMT_SVAL: a size, then that many bytes
            yield attr, data[i + 4:i + 4 + half]
            i += 4 + half
        else:            # EIFMT_NVAL, BVAL, HVAL: the value in the header
            yield attr, struct.pack("<H", half)
            i += 4


def report_elf(image):
    for name, kind, info, data, size in sections(image):
        if name.startswith(".text."):
            print(f"  {name}: {info >> 24} registers a thread, {size} bytes of code")
        elif name.startswith(".nv.shared.") or name.startswith(".nv.local."):
            print(f"  {name}: {size} bytes")
        elif name.startswith(".nv.info"):
            for attr, value in attributes(data):
                words = [struct.unpack_from("<I", value, k)[0] for k in range(0, len(value) - 3, 4)]
                label = ATTRIBUTES.get(attr, f"attribute 0x{attr:02x}")
                if attr in ATTRIBUTES or len(value) <= 8:
                    print(f"  {name}: {label}: {words or list(value)}")


def main():
    for path in sys.argv[1:]:
        blob = open(path, "rb").read()
        print(f"{path}: {len(blob)} bytes")
        starts = [m.start() for m in re.finditer(b"\x7fELF\x02", blob)]
        print(f"  {len(starts)} ELF image(s) at {starts[:8]}")
        for start in starts:
            try:
                report_elf(blob[start:])
            except (struct.error, ValueError, IndexError) as error:
                print(f"  image at {start}: not readable ({error})")
        text = blob.decode("latin-1")
        for pattern in (r"!!NV\w+\d\.\d", r"TEMP lmem\d+\[\d+\]", r"SHARED_MEMORY \d+",
                        r"SHARED \w+\[\d+\]"):
            found = sorted(set(re.findall(pattern, text)))
            if found:
                print(f"  {pattern}: {found[:10]}")
        temps = re.findall(r"\bTEMP ([^;]*);", text)
        names = sum(len([t for t in group.split(",") if t.strip() and "[" not in t]) for group in temps)
        if temps:
            print(f"  {names} TEMP registers declared (before register allocation)")


if __name__ == "__main__":
    main()
