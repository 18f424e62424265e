#!/usr/bin/env python3
"""Failed store forwards in hot code, from a callgrind profile (not part of the build).

A load from the stack that reads more bytes than the one store it overlaps wrote (or
straddles two stores) cannot take its data from the store buffer: it waits until the stores
reach the cache, about 15 cycles on the cores we measure on. LLVM makes such loads when it
keeps an aggregate on the stack (a `[SetupVert; 3]` whose address was taken, an array built in
two branches) and reads two fields back as one word. They cost nothing in an instruction count
and much in time: pass 1 of the 1M-triangle sphere lost 15 % to one of them.

Usage (docs/performance.md, *Reproduce*):

    valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file=cg.out \\
        ./target/release/illum bench scenes/bench/sphere-1m-phong.toml --frames 2 --threads 1
    python3 xtask/profile/store_forwards.py cg.out ./target/release/illum 3 20000

Arguments: the profile, the binary, the frames it ran (warm-up included) and the least
executions a frame for a load to be listed. Each line names the function, how often the load
ran a frame, the load, and the stores it overlaps with how often they ran. A store that runs
after the load within the same iteration is a false alarm; read the disassembly around it.
"""
import bisect
import collections
import re
import subprocess
import sys


def counts(profile):
    """Executions per instruction address (self cost, `--dump-instr=yes`)."""
    out, last, skip = collections.Counter(), 0, False
    for line in open(profile):
        if line.startswith("calls="):
            skip = True  # the next cost line is the call's inclusive cost
            continue
        head = line.split(" ")[0]
        if not line.strip() or "=" in head or line.startswith("#") or ":" in head:
            continue
        parts = line.split()
        a = parts[0]
        try:
            if a.startswith("0x"):
                addr = int(a, 16)
            elif a.startswith("+"):
                addr = last + int(a[1:], 0)
            elif a.startswith("-"):
                addr = last - int(a[1:], 0)
            elif a == "*":
                addr = last
            else:
                continue
        except ValueError:
            continue
        last = addr
        if skip:
            skip = False
            continue
        if len(parts) >= 3:
            out[addr] += int(parts[2])
    return out


def width(op, reg):
    """Bytes moved by a `mov`-like instruction with register operand `reg`."""
    if op in ("movaps", "movups", "movdqa", "movdqu", "movapd", "movupd"):
        return 16
    if op.startswith("vmov"):
        return 32 if reg.startswith("%ymm") else 16 if reg.startswith("%xmm") else 8
    if op in ("movsd", "movq", "movlps", "movhps"):
        return 8
    if op in ("movss", "movd", "movl"):
        return 4
    if op == "movw" or re.match(r"%r\d+w$", reg):
        return 2
    if op == "movb" or re.match(r"%r\d+b$", reg) or reg in ("%al", "%bl", "%cl", "%dl", "%sil", "%dil", "%bpl"):
        return 1
    if re.match(r"%r\d+d$", reg) or reg.startswith("%e"):
        return 4
    return 8 if reg.startswith(("%r", "$")) else 16


def main():
    profile, binary, frames, least = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    runs = counts(profile)
    nm = subprocess.run(["nm", "--defined-only", binary], capture_output=True, text=True).stdout
    syms = sorted(
        (int(f[0], 16), f[2]) for f in (l.split() for l in nm.splitlines()) if len(f) >= 3 and f[1] in "tTwW"
    )
    starts = [s for s, _ in syms]
    hot = sorted({bisect.bisect_right(starts, a) - 1 for a, c in runs.items() if c / frames >= least})
    stack = re.compile(r"(-?0x[0-9a-f]+|\d+)?\(%rsp\)$")
    for f in hot:
        lo, hi = syms[f][0], syms[f + 1][0] if f + 1 < len(syms) else syms[f][0] + 100000
        asm = subprocess.run(
            ["objdump", "-d", "--no-show-raw-insn", f"--start-address={lo}", f"--stop-address={hi}", binary],
            capture_output=True, text=True,
        ).stdout
        loads, stores = [], []
        for line in asm.splitlines():
            m = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s+(\S+),(\S+)\s*$", line)
            if not m or "mov" not in m.group(2) or m.group(2).startswith(("movs", "movz", "cmov")) and m.group(2) not in ("movss", "movsd"):
                continue
            addr, op, src, dst = int(m.group(1), 16), m.group(2), m.group(3), m.group(4)
            per_frame = runs.get(addr, 0) / frames
            to, fro = stack.match(dst), stack.match(src)
            if to and not fro:
                stores.append((int(to.group(1) or "0", 0), width(op, src), per_frame, f"{op} {src},{dst}"))
            elif fro and not to:
                loads.append((int(fro.group(1) or "0", 0), width(op, dst), per_frame, addr, f"{op} {src},{dst}"))
        for off, w, per_frame, addr, ins in loads:
            if per_frame < least:
                continue
            # Stores that overlap the load without containing it, and that run often.
            bad = [s for s in stores if s[2] >= least / 4 and s[0] < off + w and off < s[0] + s[1]
                   and not (s[0] <= off and off + w <= s[0] + s[1])]
            if bad:
                feeds = "; ".join(f"{s[3]} ({s[2]:.0f})" for s in bad[:3])
                print(f"{syms[f][1][:60]} {per_frame:9.0f} {addr:x} {ins} <= {feeds}")


if __name__ == "__main__":
    main()
