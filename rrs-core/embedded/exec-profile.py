#!/usr/bin/env python3
"""Instructions per step, and where they go, from a QEMU `-d in_asm,exec,nochain` log.

    exec-profile.py LOG ELF CORE NAME [--functions N]

`in_asm` gives the instructions of every translated block (address and disassembly), `exec`
(with `nochain`, so that every block execution is logged) their order. One loop iteration runs
from one entry of the firmware's never-inlined `step` function to the next. Prints the mean,
min, median and max per iteration; with `--functions N` also the N largest items of two
breakdowns, per iteration (means over all iterations):

* self: every executed instruction attributed to the innermost rrs-core function of its
  address's inline chain (`arm-none-eabi-addr2line -i` on the ELF's debug information), or to
  the out-of-line symbol (`arm-none-eabi-nm`) for code without one (compiler-builtins'
  `__aeabi_lmul`, ...); with the number of calls of out-of-line functions;
* inclusive: the same, but an out-of-line call is charged to its call site in `step` (a shadow
  stack: a block ending in `bl`/`blx` pushes its return address, the block starting there pops),
  labelled `observe:`/`shape:` by the outermost rrs-core frame below `step`.
"""
import collections
import re
import subprocess
import sys


def parse_log(path):
    """Blocks (start -> [(pc, mnemonic)]) and the start of every executed block, in order."""
    blocks, cur, execs = {}, None, []
    for line in open(path, errors="replace"):
        if line.startswith("IN:"):
            cur = None
        elif m := re.match(r"0x([0-9a-f]+):\s+(?:[0-9a-f]{4} ?){1,2}\s+(\S+)", line):
            pc = int(m.group(1), 16)
            if cur is None:
                cur = pc
                blocks[cur] = []
            blocks[cur].append((pc, m.group(2)))
        elif m := re.match(r"Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/", line):
            execs.append(int(m.group(1), 16))
            cur = None
    return blocks, execs


def symbols(elf):
    """Function symbols as sorted (start, end, name)."""
    out = subprocess.run(["arm-none-eabi-nm", "-S", "-C", elf], capture_output=True, text=True,
                         check=True).stdout
    syms = []
    for line in out.splitlines():
        parts = line.split(maxsplit=3)
        if len(parts) == 4 and parts[2] in "tTwW":
            start = int(parts[0], 16) & ~1
            syms.append((start, start + int(parts[1], 16), parts[3]))
    syms.sort()
    return syms


def short(name):
    """`<rrs_core::a::B<T> as rrs_core::C<..>>::f::{{closure}}` -> `B::f`."""
    name = name.replace("::{{closure}}", "")
    if name.startswith("<"):
        depth, i = 0, 0
        for i, c in enumerate(name):
            depth += c == "<"
            depth -= c == ">"
            if depth == 0:
                break
        inner, rest = name[1:i], name[i + 1:]
        ty = inner.split(" as ")[0]
        name = ty + rest
    while (stripped := re.sub(r"<[^<>]*>", "", name)) != name:
        name = stripped
    parts = name.split("::")
    return "::".join(parts[-2:]) if len(parts) > 1 and parts[-2][:1].isupper() else parts[-1]


def inline_chains(elf, pcs):
    """For every pc: its inline chain, innermost first, as full function names."""
    pcs = sorted(pcs)
    out = subprocess.run(["arm-none-eabi-addr2line", "-f", "-i", "-C", "-a", "-e", elf]
                         + [hex(p) for p in pcs], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    chains, cur = {}, None
    i = 0
    while i < len(out):
        if re.fullmatch(r"0x[0-9a-f]+", out[i]):
            cur = int(out[i], 16)
            chains[cur] = []
            i += 1
            continue
        chains[cur].append(out[i])
        i += 2  # function, then file:line
    return chains


def rrs_frames(chain):
    return [f for f in chain if f.startswith(("rrs_core::", "<rrs_core::"))]


def main():
    path, elf, target, name = sys.argv[1:5]
    top = int(sys.argv[sys.argv.index("--functions") + 1]) if "--functions" in sys.argv else 0
    blocks, execs = parse_log(path)
    syms = symbols(elf)
    step = next(s for s, _, n in syms if re.search(r"::step$", n) and not n.startswith(("<", "rrs_core")))
    marks = [i for i, pc in enumerate(execs) if pc == step]
    per = sorted(sum(len(blocks.get(pc, ())) for pc in execs[a:b]) for a, b in zip(marks, marks[1:]))
    print(f"{target} {name}: {len(per)} steps, instructions per loop iteration: mean {sum(per)/len(per):.1f}, "
          f"min {per[0]}, median {per[len(per)//2]}, max {per[-1]}")
    if not top:
        return
    steps = len(marks) - 1
    used = {pc for b in set(execs[marks[0]:marks[-1]]) for pc, _ in blocks.get(b, ())}
    chains = inline_chains(elf, used)

    def symbol_of(pc):
        for s, e, n in syms:
            if s <= pc < e:
                return n
        return "?"

    def self_label(pc):
        fr = rrs_frames(chains.get(pc, []))
        return short(fr[0]) if fr else short(symbol_of(pc))

    def site_label(pc):
        fr = rrs_frames(chains.get(pc, []))
        if not fr:
            return short(symbol_of(pc))
        phase = short(fr[-1]).split("::")[-1]
        return f"{phase}: {short(fr[0])}"

    starts = {s: n for s, _, n in syms}
    own, incl, calls = collections.Counter(), collections.Counter(), collections.Counter()
    stack = []  # (return address, call-site label)
    run = execs[marks[0]:marks[-1] + 1]
    for i, b in enumerate(run[:-1]):
        ins = blocks.get(b, ())
        if b == step:
            stack.clear()  # main's call of step: not a call site of its own
        # A return pops its frame (and any frame it skipped: a callee that did not return to
        # a block start of its own).
        if any(ret == b for ret, _ in stack):
            while stack.pop()[0] != b:
                pass
        if b in starts:
            calls[short(starts[b])] += 1
        for pc, _ in ins:
            own[self_label(pc)] += 1
            incl[stack[0][1] if stack else site_label(pc)] += 1
        if ins and ins[-1][1] in ("bl", "blx"):
            pc, mnem = ins[-1]
            ret = pc + (4 if mnem == "bl" else 2)
            callee = short(starts.get(run[i + 1], "?"))
            label = stack[0][1] if stack else f"{site_label(pc)} -> {callee}"
            stack.append((ret, label))
    total = sum(own.values())
    for title, table in (("self (inlining resolved)", own), ("inclusive, by call site in step", incl)):
        print(f"  {title}: instructions per step (share), calls per step")
        for label, n in table.most_common(top):
            c = calls.get(label.split(": ")[-1], 0) if table is own else 0
            extra = f", {c / steps:.2f} calls" if c else ""
            print(f"    {n / steps:8.1f} ({100 * n / total:4.1f}%) {label}{extra}")


if __name__ == "__main__":
    main()
