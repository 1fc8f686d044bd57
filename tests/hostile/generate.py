#!/usr/bin/env python3
"""Writes the hostile-input corpus of sdlc deterministically.

Run from anywhere: `python3 tests/hostile/generate.py`. It rewrites every generated file in
this directory (scenes `*.sdl`, sidecars `*.sdl.expect`, broken meshes under `meshes/`,
broken images under `pixmaps/`, and inputs without fixed codes under `robust/`) and removes
nothing else. The files are committed; rerun this script after changing it.

Each scene states its expected diagnostic codes on its first lines (see tests/src/hostile.rs):
    ! expect: CODE CODE|ALT ...   every item must appear (either alternative)
    ! allow: CODE ...             may appear too
    ! expect-lower: none|CODES    what `sdlc_lower::compile` alone reports, when the CLI's
                                  `check` does more (decoding pixmaps)
No other error code may appear; warnings may. Every scene here must give at least one error.
The expectations follow docs/language.md and the code registry
(crates/sdlc-diag/src/registry.rs), not whatever the implementation does today.
"""

import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
WRITTEN = []


def write(rel, data):
    path = os.path.join(HERE, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8")
    with open(path, "wb") as f:
        f.write(data)
    WRITTEN.append(rel)


def header(expect, allow="", lower=None, why="", cli_only=False):
    h = ""
    if why:
        h += "! " + why + "\n"
    h = "! expect: " + expect + "\n" + h
    if allow:
        h += "! allow: " + allow + "\n"
    if lower is not None:
        h += "! expect-lower: " + lower + "\n"
    if cli_only:
        h += "! cli-only: may exhaust memory if mishandled; only the CLI test runs it, under a memory limit\n"
    return h


def scene(name, body, expect, allow="", lower=None, why="", cli_only=False):
    """A scene whose expectation is its first comment lines."""
    if isinstance(body, str):
        body = body.encode("utf-8")
    write(name + ".sdl", header(expect, allow, lower, why, cli_only).encode() + body)


def raw_scene(name, data, expect, allow="", lower=None, why=""):
    """A scene whose first bytes are the point: the expectation goes in a sidecar."""
    write(name + ".sdl", data)
    write(name + ".sdl.expect", header(expect, allow, lower, why))


def robust(name, body, why):
    """No fixed codes: must survive (no panic, exit 0 or 1, valid IR when error-free)."""
    if isinstance(body, str):
        body = body.encode("utf-8")
    write("robust/" + name + ".sdl", ("! " + why + "\n").encode() + body)


# A deterministic byte stream (xorshift), for "binary garbage".
def garbage(n, seed=0x9E3779B9):
    x = seed
    out = bytearray()
    for _ in range(n):
        x ^= (x << 13) & 0xFFFFFFFF
        x ^= x >> 17
        x ^= (x << 5) & 0xFFFFFFFF
        out.append(x & 0xFF)
    return bytes(out)


# Syntax recovery may add these after the primary error; they are not the point of a file.
RECOVERY = "SDL0005 SDL0006 SDL0007"

# ---------------------------------------------------------------------------------------------
# 1. bad bytes


def bad_bytes():
    scene("bytes-nul", b"sphere \x00 cube\n", "SDL0001|SDL0004",
          why="a NUL byte between statements")
    scene("bytes-control", b"\x01\x02\x7f sphere\n", "SDL0001|SDL0004",
          why="control bytes are not part of SDL")
    scene("bytes-ff", b"sphere \xff cube\n", "SDL0001", why="0xFF is never UTF-8")
    scene("bytes-fe-ff-glued", b"sph\xfe\xffere\n", "SDL0001",
          why="invalid bytes inside a keyword")
    scene("bytes-continuation", b"cube \x80 \xbf\n", "SDL0001",
          why="lone UTF-8 continuation bytes")
    scene("bytes-overlong", b"cube \xc0\xaf\n", "SDL0001", why="an overlong UTF-8 encoding of /")
    scene("bytes-surrogate", b"cube \xed\xa0\x80\n", "SDL0001",
          why="a UTF-8-encoded surrogate half")
    scene("bytes-truncated-utf8", b"cube \xe2\x80", "SDL0001",
          why="a UTF-8 sequence cut by the end of the file")
    scene("bytes-em-dash", "translate 1 \u20142 3\nsphere\n", "SDL0001", allow=RECOVERY,
          why="U+2014 EM DASH is not an accepted minus")
    scene("bytes-en-dash-signed", "translate 1 \u2013-2 3\nsphere\n", "SDL0001", allow=RECOVERY,
          why="a typographic minus counts only before an unsigned number")
    scene("bytes-en-dash-exponent", "translate 1 1.5e\u20132 3\nsphere\n", "SDL0001",
          allow=RECOVERY, why="a typographic minus inside an exponent")
    scene("bytes-en-dash-alone", "translate 1 \u2013 3\nsphere\n", "SDL0001", allow=RECOVERY,
          why="a typographic minus with no number")
    scene("bytes-cp1252-dash-word", b"translate 1 \x96x 3\nsphere\n", "SDL0001", allow=RECOVERY,
          why="the Windows-1252 dash before a non-number")
    scene("bytes-latin1-keyword", b"sph\xe9re\n", "SDL0001", why="Latin-1 e-acute in a keyword")
    scene("bytes-emoji-name", "def r\U0001F600 { sphere }\nuse r\U0001F600\n", "SDL0001",
          allow="SDL0006 SDL0008 SDL0009 SDL1001 SDL1007 SDL1008",
          why="an emoji in a macro name")
    scene("bytes-all-high", bytes(range(0x80, 0x100)).replace(b"", b" ")[1:] + b"\nsphere\n",
          "SDL0001", why="every byte 0x80..0xFF, one per word")
    raw_scene("bytes-bom", b"\xef\xbb\xbfsphere\n", "SDL0001",
              why="a UTF-8 byte-order mark glued to the first keyword")
    raw_scene("bytes-utf16le", "\ufeffsphere\ncube\n".encode("utf-16-le"), "SDL0001",
              allow="SDL0004", why="UTF-16 text")
    raw_scene("bytes-garbage", garbage(4096), "SDL0001",
              allow="SDL0004 SDL0007 SDL0008 SDL0009 SDL0003 SDL0005 SDL0006 SDL1008 SDL1006 "
              "SDL1001 SDL1007 SDL2001 SDL2005 SDL1005",
              why="4 KiB of binary garbage")
    scene("bytes-nul-in-number", b"translate 1\x002 3\nsphere\n", "SDL0005",
          allow="SDL0001 SDL0004 SDL0007", why="a NUL inside a number makes it a word")
    scene("bytes-comment-ok-then-bad", b"! \x96 \xff fine in a comment\ncube \xff\n", "SDL0001",
          why="bad bytes are fine in a comment, not after it")


# ---------------------------------------------------------------------------------------------
# 2. truncated everywhere: a small scene cut at every statement boundary and mid-token, with
#    the expected codes worked out per cut.

TRUNC_TOP = [
    # (statement text, expected codes when the file ends after its k-th token, for k < len)
    "light 10 20 15 1 1 1",
    "translate 1 2 3",
    "rotate 45 0 0 1",
    "diffuse 0.9 0.1 0.1",
    "taperedCylinder 0.5",
    "makePixmap 1",
]


def truncations():
    n = 0
    prefix = ""
    for stmt in TRUNC_TOP[:-1]:
        words = stmt.split()
        # cut after the keyword and after each argument but the last: arguments are missing
        for k in range(1, len(words)):
            cut = prefix + " ".join(words[:k])
            scene("trunc-top-%02d" % n, cut, "SDL0005",
                  why="cut after `%s`: a missing number at the end of the file" % " ".join(words[:k]))
            n += 1
        # cut in the middle of the keyword: an unknown word
        kw = words[0]
        cut = prefix + kw[: len(kw) // 2]
        scene("trunc-top-%02d" % n, cut, "SDL0004",
              why="cut in the middle of `%s`" % kw)
        n += 1
        prefix += stmt + "\n"
    # the last statement needs a word argument
    scene("trunc-top-%02d" % n, prefix + "makePixmap 1", "SDL0006",
          why="cut before the file name of `makePixmap`")
    n += 1
    scene("trunc-top-%02d" % n, prefix + "makePixmap", "SDL0005",
          why="cut before the slot of `makePixmap`")
    n += 1

    # inside a macro: every cut after the `{` leaves the body unterminated
    body = ["push", "translate 1 0 0", "scale 2 2 2", "sphere", "pop"]
    start = "def thing {"
    scene("trunc-def-00", "def", "SDL0006", why="cut after `def`")
    scene("trunc-def-01", "def thing", "SDL1008", allow="SDL1006",
          why="cut after the macro name")
    scene("trunc-def-02", start, "SDL1006", why="cut right after the `{`")
    n = 3
    sofar = start
    for stmt in body:
        words = stmt.split()
        for k in range(1, len(words)):
            scene("trunc-def-%02d" % n, sofar + " " + " ".join(words[:k]), "SDL1006 SDL1005|SDL0005",
                  why="cut inside `%s` in an open body" % stmt)
            n += 1
        kw = words[0]
        if len(kw) > 2:
            scene("trunc-def-%02d" % n, sofar + " " + kw[: len(kw) // 2], "SDL1006 SDL0004",
                  allow="SDL1005", why="cut in the middle of `%s` in an open body" % kw)
            n += 1
        sofar += " " + stmt
        scene("trunc-def-%02d" % n, sofar, "SDL1006", why="cut after `%s` in an open body" % stmt)
        n += 1
    full = sofar + " }\n"
    scene("trunc-def-%02d" % n, full + "use", "SDL0006", why="cut after `use`")
    n += 1
    scene("trunc-def-%02d" % n, full + "use th", "SDL1001", why="cut in the middle of a macro name")
    n += 1
    scene("trunc-def-%02d" % n, "union\nsphere\n", "SDL2005", why="cut before the second operand")
    n += 1
    scene("trunc-def-%02d" % n, "union\n", "SDL2005", why="cut after a boolean word")
    n += 1
    scene("trunc-def-%02d" % n, "light 1 2 3 1 1 1\nunion sphere intersection cube", "SDL2005",
          why="the inner boolean is cut short")


# ---------------------------------------------------------------------------------------------
# 3. numbers


def numbers():
    scene("num-1e309", "translate 1e309 0 0\nsphere\n", "SDL0003", allow=RECOVERY,
          why="a number above the largest f64")
    scene("num-neg-1e309", "translate -1e309 0 0\nsphere\n", "SDL0003", allow=RECOVERY,
          why="a number below the most negative f64")
    scene("num-400-digits", "translate " + "9" * 400 + " 0 0\nsphere\n", "SDL0003",
          allow=RECOVERY, why="a 400-digit integer")
    scene("num-huge-exponent", "background 1e99999999999999999999 0 0\n", "SDL0003",
          allow=RECOVERY, why="an exponent that overflows any integer")
    scene("num-en-dash-1e309", "translate \u20131e309 0 0\nsphere\n", "SDL0003",
          allow=RECOVERY + " SDL0001", why="a non-finite number behind a typographic minus")
    scene("num-1e-400-scale", "scale 1e-400 1 1\nsphere\n", "SDL2002",
          why="1e-400 rounds to 0: a singular scale")
    scene("num-tiny-exponent-scale", "scale 1 1e-99999999999999999999 1\nsphere\n", "SDL2002",
          why="an exponent that underflows to 0")
    scene("num-neg-zero-scale", "scale 1 1 -0\nsphere\n", "SDL2002", why="-0 is a zero factor")
    scene("num-zero-scale-in-macro", "def flat { scale 0 1 1 }\nuse flat\ncube\n", "SDL2002",
          why="a singular scale from a macro")
    scene("num-nan-word", "translate nan 0 0\nsphere\n", "SDL0005", allow="SDL0004 SDL0007",
          why="`nan` is not a number")
    scene("num-inf-word", "background inf 0 0\n", "SDL0005", allow="SDL0004 SDL0007",
          why="`inf` is not a number")
    scene("num-hex", "translate 0x10 0 0\nsphere\n", "SDL0005", allow="SDL0004 SDL0007",
          why="hex literals are not SDL numbers")
    scene("num-comma", "translate 1,5 0 0\nsphere\n", "SDL0005", allow="SDL0004 SDL0007",
          why="a decimal comma")
    scene("num-suffix", "translate 1.5f 0 0\nsphere\n", "SDL0005", allow="SDL0004 SDL0007",
          why="a C float suffix")
    scene("num-double-sign", "translate --1 0 0\nsphere\n", "SDL0005", allow="SDL0004 SDL0007",
          why="two signs")


# ---------------------------------------------------------------------------------------------
# 4. counts and whole-number arguments


def counts():
    scene("count-params-1e12", "parameters 1e12 1 2 3\nsphere\n", "SDL0012",
          allow="SDL0011 SDL0007", why="a count that must not be allocated")
    scene("count-params-1e300", "parameters 1e300 1\nsphere\n", "SDL0012",
          allow="SDL0011 SDL0007", why="a count far beyond any integer type")
    scene("count-params-neg", "parameters -5 1 2\nsphere\n", "SDL0012",
          allow="SDL0011 SDL0007", why="a negative count")
    scene("count-params-short", "parameters 3 1 2\n", "SDL0011", allow="SDL0005",
          why="fewer numbers than announced at the end of the file")
    scene("count-params-word", "parameters 3 1 2 sphere\n", "SDL0011", allow="SDL0005",
          why="fewer numbers than announced before the next statement")
    scene("count-params-million", "parameters 1000000 1 2\nsphere\n", "SDL0011",
          allow="SDL0012 SDL0005", why="a count of a million with two numbers")
    scene("count-maxrec-1e30", "maxRecursionDepth 1e30\nsphere\n", "SDL0012",
          why="a recursion depth no integer holds")
    scene("count-maxrec-neg", "maxRecursionDepth -5\nsphere\n", "SDL0012|SDL2014",
          why="a negative recursion depth")
    scene("count-texture-1e30", "texture 1e30\nsphere\n", "SDL0012",
          why="a texture number no integer holds")
    scene("count-texture-neg-1e30", "texture -1e30\nsphere\n", "SDL0012",
          why="a very negative texture number")
    scene("count-pixmap-slot-neg", "makePixmap -1 pixmaps/ok.ppm\ntexture 1\nsphere\n",
          "SDL0012", allow="SDL2010", why="a negative pixmap slot")
    scene("count-pixmap-slot-1e12", "makePixmap 1e12 pixmaps/ok.ppm\ntexture 1\nsphere\n",
          "SDL0012", allow="SDL2010", why="a pixmap slot no integer holds")


# ---------------------------------------------------------------------------------------------
# 5. deep nesting and long inputs


def nesting():
    scene("deep-def-10000", "def a { " * 10000, "SDL0010",
          allow="SDL1004 SDL1006 SDL1002 SDL0009", why="10,000 nested unterminated defs")
    scene("deep-def-closed-200", "".join("def a%d { " % i for i in range(200)) + "sphere" +
          " }" * 200 + "\nuse a0\n", "SDL0010|SDL1004", allow="SDL1001 SDL0008 SDL1006",
          why="200 nested defs, all closed")
    scene("deep-open-brace-100000", "{" * 100000, "SDL0009|SDL0010",
          allow="SDL0009 SDL0010 SDL0008", why="100,000 `{`")
    scene("deep-close-brace-10000", "}" * 10000, "SDL0008", why="10,000 `}`")
    scene("deep-braces-in-def", "def a { " + "{ " * 1000 + "sphere }\nuse a\n", "SDL0009|SDL0010",
          allow="SDL0009 SDL0010 SDL0008 SDL1006 SDL1001", why="bare braces inside a body")
    scene("deep-nested-def-2", "def a { def b { sphere } }\nuse a\n", "SDL1004",
          allow="SDL0008 SDL1001", why="a def inside a def")
    scene("deep-unterminated-def", "def a { sphere\nuse a\n", "SDL1006",
          allow="SDL1003 SDL1001", why="a body never closed")
    scene("deep-unions-100000", "union\n" * 100000, "SDL2005", allow="SDL2013",
          why="100,000 booleans with no operands")
    scene("deep-unions-20000-spheres", "union " * 20000 + "\n" + "sphere " * 20001 + "\n",
          "SDL2013", why="a boolean tree 20,000 deep")
    scene("deep-differences-1000-missing", "difference cube " * 1000 + "\n", "SDL2005",
          allow="SDL2013", why="a chain of differences whose last one lacks an operand")
    scene("deep-use-chain-10000",
          "def m0 { sphere }\n" + "".join("def m%d { use m%d }\n" % (i, i - 1)
                                         for i in range(1, 10001)) + "use m10000\n",
          "SDL1009", why="macro uses nested 10,000 deep")
    scene("long-word-100k", "s" * 100000 + "\n", "SDL0004", why="a 100 KB unknown word")
    scene("long-word-near-keyword", "sphere" * 20000 + "\n", "SDL0004",
          why="a 120 KB word close to a keyword")
    scene("long-many-unknown-20000", "x\n" * 20000, "SDL0004",
          why="20,000 unknown words, one error each")
    scene("long-many-numbers-50000", "1 " * 50000 + "\n", "SDL0007",
          why="50,000 numbers where statements should start")


# ---------------------------------------------------------------------------------------------
# 6. macro bombs


def bombs():
    def doubling(base, levels):
        s = "def b0 { %s }\n" % base
        for i in range(1, levels + 1):
            s += "def b%d { use b%d use b%d }\n" % (i, i - 1, i - 1)
        return s + "use b%d\n" % levels

    scene("bomb-double-40", doubling("sphere", 40), "SDL1010",
          why="each macro uses the previous twice: 2^40 spheres")
    scene("bomb-double-40-empty", doubling("", 40), "SDL1010",
          why="2^40 expansions of an empty body: the work counts, not only the output")
    scene("bomb-double-63-push-pop", doubling("push pop", 63), "SDL1010|SDL1009",
          why="2^64 statements overflow a 64-bit counter")
    scene("bomb-double-1000", doubling("sphere", 1000), "SDL1010|SDL1009",
          why="2^1000 statements, nested 1000 deep")
    wide = "def w0 { cube }\n" + "".join(
        "def w%d { %s }\n" % (i, " ".join(["use w%d" % (i - 1)] * 10)) for i in range(1, 13))
    scene("bomb-wide-10-pow-12", wide + "use w12\n", "SDL1010", why="ten uses per level, 12 levels")
    scene("bomb-self", "def a { use a }\nuse a\n", "SDL1003", why="a macro that uses itself")
    scene("bomb-self-after-work", "def a { sphere translate 1 0 0 use a }\nuse a\n", "SDL1003",
          why="self use after some statements")
    scene("bomb-mutual", "def a { use b }\ndef b { use a }\nuse a\n", "SDL1003",
          why="mutual recursion")
    scene("bomb-mutual-3", "def a { cube use b }\ndef b { use c }\ndef c { use a }\nuse b\n",
          "SDL1003", why="a cycle of three")
    scene("bomb-cycle-after-chain",
          "def m0 { use m50 }\n" + "".join("def m%d { use m%d }\n" % (i, i - 1)
                                          for i in range(1, 51)) + "use m50\n",
          "SDL1003", allow="SDL1009", why="a cycle 51 macros long")
    scene("bomb-cycle-and-bomb", doubling("use b40", 40), "SDL1003", allow="SDL1010 SDL1009",
          why="a doubling bomb whose base uses the top")
    # Provenance: each object keeps the chain of `use` sites that made it, so a million
    # objects behind 50 long-named wrapper macros hold 50 million sites (14 GB) although the
    # statement count is far below the expansion limit. The limit has to count that too.
    chain = "def w0 { cube }\n" + "".join(
        "def w%d { %s }\n" % (i, " ".join(["use w%d" % (i - 1)] * 10)) for i in range(1, 7))
    prev = "w6"
    for i in range(50):
        cur = "c%d_%s" % (i, "x" * 200)
        chain += "def %s { use %s }\n" % (cur, prev)
        prev = cur
    scene("bomb-provenance-chains", chain + "use %s\n" % prev, "SDL1010", allow="SDL1009",
          cli_only=True, why="10^6 cubes, each behind 56 nested uses of 200-byte names")
    # Five million pops, each an error, within the expansion limit of 10^7 statements (the
    # `use`s count too): the diagnostics themselves must be bounded.
    pops = "def p0 { pop pop pop pop pop }\n" + "".join(
        "def p%d { %s }\n" % (i, " ".join(["use p%d" % (i - 1)] * 10)) for i in range(1, 7))
    scene("bomb-pop-5-million", pops + "use p6\n", "SDL2001", cli_only=True,
          why="5 x 10^6 pop underflows from six levels of macros")
    scene("bomb-use-undefined", "def a { use nothere }\nuse a\n", "SDL1001",
          why="a body using a name never defined")
    scene("bomb-use-before-def", "use a\ndef a { sphere }\n", "SDL1001",
          why="a top-level use before the def")
    scene("bomb-redefine", "def a { sphere }\ndef a { cube }\nuse a\n", "SDL1002",
          why="a second def of the same name")
    scene("bomb-keyword-name", "def sphere { cube }\nuse sphere\n", "SDL1007",
          allow="SDL1001 SDL0006", why="a keyword as macro name")
    scene("bomb-number-name", "def 12 { cube }\n", "SDL1007|SDL0006",
          allow="SDL1007 SDL0006 SDL0009 SDL0008 SDL1008 SDL0007", why="a number as macro name")
    scene("bomb-many-defs-10000",
          "".join("def d%d { }\n" % i for i in range(10000)) + "pop\n", "SDL2001",
          why="10,000 macros, all unused, then an error")
    scene("bomb-many-uses-20000", "def a { }\n" + "use a\n" * 20000 + "pop\n", "SDL2001",
          why="20,000 uses of an empty macro, then an error")
    scene("bomb-unused-self-and-error", "def a { use a }\npop\n", "SDL2001", allow="SDL1003",
          why="an unused self-using macro (never expanded) beside a real error")


# ---------------------------------------------------------------------------------------------
# 7. the transformation stack and other semantics


def semantics():
    scene("pop-one", "pop\n", "SDL2001", why="pop on the base matrix")
    scene("pop-storm-10000", "pop\n" * 10000, "SDL2001", why="10,000 pops on the base matrix")
    scene("pop-after-push", "push\npop\npop\nsphere\n", "SDL2001", why="one pop too many")
    scene("pop-identity", "identityAffine\npop\n", "SDL2001",
          why="identityAffine does not push")
    scene("pop-in-macro", "def p { pop }\npush\nuse p\nuse p\n", "SDL2001",
          why="a macro pops once too often")
    scene("pop-storm-macro", "def p { pop pop pop pop }\n" +
          "".join("def q%d { use %s use %s use %s use %s }\n" % ((i,) + (("p" if i == 0 else "q%d" % (i - 1)),) * 4)
                  for i in range(5)) + "use q4\n",
          "SDL2001", allow="SDL1010", why="4^6 pops from macros")
    scene("push-1000-then-pop-1001", "push\n" * 1000 + "pop\n" * 1001, "SDL2001",
          why="balanced until the last pop")
    scene("sem-zero-axis", "rotate 45 0 0 0\nsphere\n", "SDL2003", why="rotation about nothing")
    scene("sem-scale-zero", "scale 1 0 1\nsphere\n", "SDL2002", why="a zero scale factor")
    scene("sem-two-cameras", "camera 5 5 5 0 0 0 0 1 0 45\ncamera 1 1 1 0 0 0 0 1 0 45\n",
          "SDL2004", why="a second camera")
    scene("sem-camera-eye-is-look", "camera 1 1 1 1 1 1 0 1 0 45\nsphere\n", "SDL2011",
          why="eye and look-at point coincide")
    scene("sem-camera-up-parallel", "camera 0 5 0 0 0 0 0 1 0 45\nsphere\n", "SDL2011",
          why="up parallel to the view direction")
    scene("sem-camera-negative-angle", "camera 5 5 5 0 0 0 0 1 0 -45\nsphere\n",
          "SDL2014|SDL2011", why="a negative view angle")
    scene("sem-negative-cutoff", "minReflectivity -1\nsphere\n", "SDL2014",
          why="a negative reflection cut-off")
    scene("sem-negative-colour", "diffuse -1 0 0\nsphere\n", "SDL2006", why="a negative colour")
    scene("sem-speed-of-light-zero", "speedOfLight 0\nsphere\n", "SDL2006",
          why="light that does not move")
    scene("sem-specular-exponent-neg", "specularExponent -2\nsphere\n", "SDL2006",
          why="a negative Phong exponent")
    scene("sem-texture-undefined", "texture 3\nsphere\n", "SDL2010", why="no makePixmap 3")
    scene("sem-union-missing", "union\nsphere\n", "SDL2005", why="one operand")
    scene("sem-difference-empty", "difference\n", "SDL2005", why="no operands")
    scene("syn-unknown", "sphre\n", "SDL0004", why="a misspelt keyword")
    scene("syn-number-start", "1 2 3\n", "SDL0007", why="numbers with no statement")
    scene("syn-stray-close", "sphere }\n", "SDL0008", why="a `}` that closes nothing")
    scene("syn-stray-open", "{ sphere }\n", "SDL0009", allow="SDL0008", why="a `{` outside a def")
    scene("syn-def-no-brace", "def a sphere\n", "SDL1008", allow="SDL1006 SDL3006",
          why="`def NAME` with no `{`")
    scene("syn-use-keyword-arg", "use sphere\n", "SDL1001|SDL1007|SDL0006",
          allow="SDL1001 SDL1007 SDL0006",
          why="`use` of a keyword")
    scene("syn-incomplete-body", "def t { translate 1 2 }\nuse t\nsphere\n", "SDL1005",
          allow="SDL0005", why="a body ending in the middle of a statement")
    scene("syn-mesh-no-path", "mesh\n", "SDL0006", why="`mesh` with no file")
    scene("syn-keyword-as-number", "translate 1 sphere 3\n", "SDL0005", allow="SDL0007",
          why="a keyword where a number should be")
    scene("syn-errors-everywhere", "1\nsphre\n}\npop\ntexture 9\nsphere\nunion cube\n", "SDL0004 SDL0007 SDL0008 SDL2001 SDL2005 SDL2010",
          why="one of each: all of them are reported in one run")


# ---------------------------------------------------------------------------------------------
# 8. broken .3vn meshes next to scenes that use them


TETRA = "4 4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -1\n0 -1 0\n-1 0 0\n1 1 1\n" \
        "3 0 2 1 0 0 0\n3 0 1 3 1 1 1\n3 0 3 2 2 2 2\n3 1 2 3 3 3 3\n"


def meshes():
    broken = {
        "empty": ("", "an empty file"),
        "short": ("8 6 6\n1 2 3\n", "a file that stops after one vertex"),
        "counts-only": ("4 4 4\n", "the counts and nothing else"),
        "wrong-counts": ("5 4 4\n" + TETRA.split("\n", 1)[1], "claims 5 vertices, has 4"),
        "vertex-index-range": (TETRA.replace("3 1 2 3 3 3 3", "3 1 2 99 3 3 3"),
                               "a vertex index out of range"),
        "normal-index-range": (TETRA.replace("3 1 2 3 3 3 3", "3 1 2 3 3 3 4"),
                               "a normal index out of range"),
        "negative-index": (TETRA.replace("3 1 2 3 3 3 3", "3 1 2 -1 3 3 3"),
                           "a negative vertex index"),
        "fractional-index": (TETRA.replace("3 1 2 3 3 3 3", "3 1 2 1.5 3 3 3"),
                             "a fractional vertex index"),
        "index-4294967296": (TETRA.replace("3 1 2 3 3 3 3", "3 1 2 4294967296 3 3 3"),
                             "an index that wraps a u32"),
        "nan-coordinate": (TETRA.replace("1 0 0\n0 1 0", "nan 0 0\n0 1 0", 1),
                           "`nan` as a coordinate"),
        "inf-coordinate": (TETRA.replace("1 0 0\n0 1 0", "1e999 0 0\n0 1 0", 1),
                           "a coordinate that overflows"),
        "negative-counts": ("-4 4 4\n" + TETRA.split("\n", 1)[1], "a negative vertex count"),
        "fractional-counts": ("3.5 4 4\n" + TETRA.split("\n", 1)[1], "a fractional count"),
        "face-two-vertices": ("3 1 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n2 0 1 0 0\n",
                              "a face with two vertices"),
        "face-zero-vertices": ("3 1 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0\n",
                               "a face with no vertices"),
        "face-claims-1e12": ("3 1 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1000000000000 0 1 2\n",
                             "a face claiming 10^12 vertices"),
        "counts-1e12": ("1000000000000 1 1\n0 0 0\n", "10^12 vertices claimed by 12 bytes"),
        "counts-20-digits": ("99999999999999999999 99999999999999999999 1\n",
                             "counts no integer holds"),
        "words": ("four four four\n", "words instead of numbers"),
        "comment": ("! a comment\n" + TETRA, "comments are not part of .3vn"),
        "en-dash": (TETRA.replace("0 0 -1", "0 0 \u20131"), "a typographic minus"),
    }
    for name, (text, why) in sorted(broken.items()):
        write("meshes/%s.3vn" % name, text)
        expect = "SDL2008"
        if name in ("counts-1e12", "counts-20-digits", "face-claims-1e12"):
            expect = "SDL2008|SDL2012"
        scene("mesh-" + name, "mesh meshes/%s.3vn\n" % name, expect, why=why)
    write("meshes/binary.3vn", garbage(2048, seed=12345))
    scene("mesh-binary", "mesh meshes/binary.3vn\n", "SDL2008", why="binary garbage as a mesh")
    write("meshes/ok-tetra.3vn", TETRA)
    scene("mesh-missing", "mesh meshes/does-not-exist.3vn\n", "SDL2007", why="no such file")
    scene("mesh-directory", "mesh meshes\n", "SDL2007", why="a directory as a mesh")
    scene("mesh-dot", "mesh .\n", "SDL2007", why="the scene's own directory as a mesh")
    # Devices and FIFOs as meshes and pixmaps (refused before reading: they might never end)
    # are made at test time in a private directory by crates/sdlc/tests/hostile.rs; the
    # corpus names none of the machine's own.
    scene("mesh-scene-as-mesh", "mesh mesh-missing.sdl\n", "SDL2008",
          why="a scene file read as a mesh")
    scene("mesh-errors-continue",
          "mesh meshes/short.3vn\npop\nmesh meshes/does-not-exist.3vn\nmesh meshes/ok-tetra.3vn\nsphre\n",
          "SDL2008 SDL2001 SDL2007 SDL0004",
          why="file errors never hide the other diagnostics")
    scene("mesh-twice-in-bomb",
          "def m { mesh meshes/short.3vn }\n" + "".join(
              "def n%d { use %s use %s }\n" % (i, "m" if i == 0 else "n%d" % (i - 1),
                                               "m" if i == 0 else "n%d" % (i - 1))
              for i in range(12)) + "use n11\n",
          "SDL2008", why="the same broken mesh used 4096 times")


# ---------------------------------------------------------------------------------------------
# 9. pixmaps


def bmp_header(width, height, data=b""):
    row = (width * 3 + 3) & ~3
    size = 54 + row * abs(height)
    return (b"BM" + struct.pack("<IHHI", size & 0xFFFFFFFF, 0, 0, 54) +
            struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, (row * abs(height)) & 0xFFFFFFFF,
                        2835, 2835, 0, 0) + data)


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def pixmaps():
    write("pixmaps/ok.ppm", b"P6 2 2 255\n" + bytes([255, 0, 0] * 4))
    write("pixmaps/garbage.bmp", garbage(1000, seed=777))
    write("pixmaps/empty.bmp", b"")
    write("pixmaps/huge-header.bmp", bmp_header(100000, 100000, b"\0" * 64))
    write("pixmaps/huge-negative-height.bmp", bmp_header(100000, -100000, b"\0" * 64))
    write("pixmaps/truncated.bmp", bmp_header(4, 4, b"\x10" * 10))
    png = b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0))
    write("pixmaps/huge-header.png",
          png + png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) + png_chunk(b"IEND", b""))
    write("pixmaps/huge-header.ppm", b"P6 100000 100000 255\n" + b"\0" * 64)
    write("pixmaps/zero-size.ppm", b"P6 0 0 255\n")
    write("pixmaps/ppm-text-garbage.ppm", b"P6 two two 255\n")

    def use(path):
        return "makePixmap 1 %s\ntexture 1\nsphere\n" % path

    scene("pixmap-missing", use("pixmaps/nope.bmp"), "SDL2009", why="no such file")
    scene("pixmap-directory", use("."), "SDL2009", why="a directory as an image")
    scene("pixmap-garbage", use("pixmaps/garbage.bmp"), "SDL5001", lower="none",
          why="binary garbage with an image name")
    scene("pixmap-empty", use("pixmaps/empty.bmp"), "SDL5001", allow="SDL2009",
          lower="none", why="an empty image file")
    scene("pixmap-scene-as-image", use("pixmap-missing.sdl"), "SDL5001", lower="none",
          why="a scene file as an image")
    scene("pixmap-huge-bmp", use("pixmaps/huge-header.bmp"), "SDL5003|SDL5001",
          allow="SDL5003 SDL5001", lower="none",
          why="a BMP header claiming 100000 x 100000: must not allocate 30 GB")
    scene("pixmap-huge-bmp-negative-height", use("pixmaps/huge-negative-height.bmp"),
          "SDL5003|SDL5001", allow="SDL5003 SDL5001", lower="none",
          why="a top-down BMP header claiming 100000 x 100000")
    scene("pixmap-huge-png", use("pixmaps/huge-header.png"), "SDL5003|SDL5001",
          allow="SDL5003 SDL5001", lower="none", why="a PNG header claiming 100000 x 100000")
    scene("pixmap-huge-ppm", use("pixmaps/huge-header.ppm"), "SDL5003|SDL5001",
          allow="SDL5003 SDL5001", lower="none", why="a PPM header claiming 100000 x 100000")
    scene("pixmap-truncated-bmp", use("pixmaps/truncated.bmp"), "SDL5001", lower="none",
          why="a 4 x 4 BMP with 10 bytes of pixels")
    scene("pixmap-zero-size", use("pixmaps/zero-size.ppm"), "SDL5001", lower="none",
          why="a 0 x 0 image")
    scene("pixmap-ppm-garbage", use("pixmaps/ppm-text-garbage.ppm"), "SDL5001", lower="none",
          why="a PPM header with words for sizes")
    scene("pixmap-errors-continue",
          "makePixmap 1 pixmaps/nope.bmp\nmakePixmap 2 pixmaps/ok.ppm\ntexture 1\nsphere\n"
          "texture 2\ncube\npop\ntexture 7\ncube\n", "SDL2009 SDL2001 SDL2010",
          why="a missing image never hides the other diagnostics")


# ---------------------------------------------------------------------------------------------
# 10. inputs with no fixed codes: they must survive


def robust_inputs():
    robust("overflowing-product", "scale 1e300 1e300 1e300\nscale 1e300 1e300 1e300\nsphere\n",
           "each scale is finite, their product is not: the IR must stay finite")
    robust("translate-overflow", "translate 1e308 0 0\nscale 10 10 10\ntranslate 1e308 0 0\ncube\n",
           "translations that overflow when combined")
    robust("denormal-scale", "scale 1e-320 1 1\nsphere\n",
           "a denormal scale factor: nearly singular, inverse overflows")
    robust("fraction-400-digits", "translate 0." + "3" * 400 + " 0 0\nsphere\n",
           "a 400-digit fraction is an ordinary number")
    robust("push-20000", "push\n" * 20000 + "sphere\n", "20,000 pushes never popped")
    robust("mirrors-depth-1e9",
           "maxRecursionDepth 1000000000\nminReflectivity 0\nreflectivity 1\ntransparency 1\n"
           "minTransparency 0\nlight 0 0 0 1 1 1\npush translate 0 0 -2 cube pop\n"
           "push translate 0 0 2 cube pop\n",
           "a billion-deep recursion limit between two perfect mirrors")
    robust("cr-line-endings", "light 1 2 3 1 1 1\rsphere\rcube\r", "old Mac line endings")
    robust("empty", "", "an empty scene")
    robust("only-comment", "! nothing but a comment", "a comment without a newline")
    robust("degenerate-mesh-face", "mesh ../meshes/degenerate.3vn\n", "a face with no area")
    write("meshes/degenerate.3vn", "3 1 1\n0 0 0\n0 0 0\n0 0 0\n0 0 1\n3 0 1 2 0 0 0\n")
    robust("empty-mesh", "mesh ../meshes/zero.3vn\n", "a mesh with no vertices or faces")
    write("meshes/zero.3vn", "0 0 0\n")
    robust("many-materials", "".join("push translate %d 0 %d diffuse %d 0 0 sphere pop\n" % (i % 71, i // 71, i % 997)
                                     for i in range(5000)),
           "5,000 objects with many distinct materials (interning)")
    robust("coincident-500", "sphere\n" * 500, "500 spheres in the same place: every ray hits all")
    robust("coincident-20000", "light 3 3 3 1 1 1\n" + "sphere\n" * 20000,
           "20,000 spheres in one place: obvhs's PLOC BVH builder is quadratic on them (15 s)")
    robust("row-of-16384-cubes", "light 3 3 3 1 1 1\ndef r0 { translate 2 0 0 cube }\n" + "".join(
        "def r%d { use r%d use r%d }\n" % (i, i - 1, i - 1) for i in range(1, 15)) + "use r14\n",
        "cubes at even integers along x: exact ties made obvhs's PLOC builder quadratic (2 s)")
    robust("parameters-fraction", "parameters 2.5 1 2\nsphere\n",
           "a fractional count is truncated with a warning")
    robust("huge-but-finite-colours", "background 1e308 1e308 1e308\nemissive 1e308 0 0\n"
           "light 0 10 0 1e308 1e308 1e308\nsphere\n", "colours near the top of f64")
    robust("ten-thousand-cubes", "scale .01 .01 .01\ndef w0 { translate 3 0 0 cube }\n" + "".join(
        "def w%d { %s }\n" % (i, " ".join(["use w%d" % (i - 1)] * 10)) for i in range(1, 5)) +
        "use w4\n", "10^4 cubes from four levels of macros: big, but a scene")
    robust("bvh-huge-tapered-cylinders", "taperedCylinder 1e20\nsphere\n" * 8,
           "found by the ir_render fuzzer: obvhs's CWBVH conversion panicked on these boxes")
    robust("huge-and-tiny-together", "push scale 1e30 1e30 1e30 sphere pop\n"
           "push scale 1e-30 1e-30 1e-30 sphere pop\n" + "cube\n" * 8,
           "boxes 60 orders of magnitude apart in one BVH")
    robust("unused-self-def", "def a { sphere use a }\nsphere\n",
           "a self-using macro that is never expanded")


def main():
    bad_bytes()
    truncations()
    numbers()
    counts()
    nesting()
    bombs()
    semantics()
    meshes()
    pixmaps()
    robust_inputs()
    scenes = [w for w in WRITTEN if w.endswith(".sdl") and "/" not in w]
    print("wrote %d files, %d hostile scenes, %d robust inputs" % (
        len(WRITTEN), len(scenes), len([w for w in WRITTEN if w.startswith("robust/")])))


if __name__ == "__main__":
    main()
