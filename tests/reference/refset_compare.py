"""Normalisation and comparison of the reference set's files (tests/reference/README.md).

Stdlib only. refset.py runs the scenes; this module turns each output file into the bytes that
are hashed (normalise), describes a file for the manifest (describe) and names what differs
between a file and its reference (explain).
"""
import hashlib
import json
import re

# Fields that change from one run of the same build to the next, or with where the run happens,
# and say nothing about the simulation. Each is replaced by NORMALISED before hashing, so that the
# key stays in the file (a removed key is still a difference). Found by running the set twice, in
# two work directories, and diffing every file (README.md, "Volatile fields").
NORMALISED = '"<normalised>"'
VOLATILE_KEYS = {
    # The release number: a version bump changes no result.
    "summary.json": ["version"],
    # Timings of the process (wall and CPU time, ns per element-step), and the thread count,
    # which is the run's setting (outputs are bit-identical for any count).
    "timing.json": ["wall_time_s", "cpu_time_s", "wall_time_s_this_process", "cpu_time_s_this_process",
                    "ns_per_element_step_wall", "threads"],
}
# Absolute paths of the work directory and of the repository (e.g. an outline given on the command
# line, echoed into a table) are replaced by these in every text file.
WORK_PLACEHOLDER = "<work>"
REPO_PLACEHOLDER = "<repo>"

BINARY_SUFFIXES = (".state", ".vtp")
VTK_SECTIONS = ("PointData", "CellData", "Points", "Verts", "Lines", "Polys", "Strips")


def sha256(data):
    return hashlib.sha256(data).hexdigest()


def is_binary(relpath):
    return relpath.endswith(BINARY_SUFFIXES)


def volatile_keys(relpath):
    return VOLATILE_KEYS.get(relpath.rsplit("/", 1)[-1], [])


def normalise(relpath, data, work, repo):
    """The bytes that are hashed and stored for one output file."""
    if is_binary(relpath):
        return data
    text = data.decode("utf-8")
    # The work directory first: it may lie inside the repository (build/reference_set).
    text = text.replace(str(work), WORK_PLACEHOLDER).replace(str(repo), REPO_PLACEHOLDER)
    for key in volatile_keys(relpath):
        # One-line scalar values of a JSON object written one key per line (the runner's style).
        # A volatile key that went missing leaves the text as it is: the hash then differs and
        # explain() names the key as gone.
        text = re.sub(r'^(\s*"%s": )(.*?)(,?)$' % re.escape(key), r"\g<1>%s\g<3>" % NORMALISED, text,
                      flags=re.MULTILINE)
    return text.encode("utf-8")


def vtp_arrays(data):
    """Per-array SHA-256 (16 hex digits) of a VTK XML PolyData file with one raw appended block,
    keyed 'Section/Name', plus 'header' for the XML before the data. None if it is not such a file."""
    marker = data.find(b'<AppendedData encoding="raw">')
    if marker < 0:
        return None
    start = data.find(b"_", marker)
    if start < 0:
        return None
    start += 1
    header = data[:marker].decode("utf-8", "replace")
    arrays = {"header": sha256(data[:start])[:16]}
    section = ""
    for m in re.finditer(r"<(/?)(%s|DataArray)\b([^>]*)>" % "|".join(VTK_SECTIONS), header):
        closing, tag, attrs = m.group(1), m.group(2), m.group(3)
        if tag != "DataArray":
            section = "" if closing else tag
            continue
        name = re.search(r'Name="([^"]*)"', attrs)
        offset = re.search(r'offset="(\d+)"', attrs)
        if not name or not offset:
            return None
        at = start + int(offset.group(1))
        if at + 8 > len(data):
            return None
        size = int.from_bytes(data[at:at + 8], "little")
        arrays["%s/%s" % (section, name.group(1))] = sha256(data[at + 8:at + 8 + size])[:16]
    return arrays


class _Reader:
    """Little-endian reader of the state file's encoding (docs/output-format.md, "Encoding")."""

    def __init__(self, data):
        self.data, self.at = data, 0

    def take(self, n):
        if n < 0 or self.at + n > len(self.data):
            raise ValueError("truncated")
        chunk = self.data[self.at:self.at + n]
        self.at += n
        return chunk

    def u64(self):
        return int.from_bytes(self.take(8), "little")

    def counted(self, width):
        return self.take(self.u64() * width)


def state_sections(data):
    """Per-field SHA-256 (16 hex digits) of a state file of format version 7, keyed by the field
    names of docs/output-format.md ("State files", Layout). None for another version or a file
    this reader does not follow, so that a deliberate format change falls back to the whole-file
    hash instead of failing."""
    try:
        r = _Reader(data)
        if r.take(8) != b"CLUMP2DS" or r.u64() != 7:
            return None
        out = {}

        def field(name, chunk):
            out[name] = sha256(chunk)[:16]

        field("scene_hash", r.counted(1))
        field("clock", r.take(24))
        field("initial_domain", r.take(16))
        field("energy", r.take(72))
        field("cell", r.take(8 + 12 * 8))
        for name in ("x", "y", "theta", "vx", "vy", "omega", "mass", "inertia", "inv_mass", "inv_inertia", "area"):
            field("grains." + name, r.counted(8))
        field("grains.blocked", r.counted(1))
        for name in ("first_element", "element_count", "type"):
            field("grains." + name, r.counted(4))
        field("elements.grain", r.counted(4))
        for name in ("ox", "oy", "radius"):
            field("elements." + name, r.counted(8))
        start = r.at
        for _ in range(r.u64()):
            r.counted(1)
            r.take(48)
        field("walls", data[start:r.at])
        for name in ("a", "b", "image_x", "image_y", "touching"):
            field("pairs." + name, r.counted(4))
        for name in ("normal_force", "shear_force"):
            field("pairs." + name, r.counted(8))
        for name in ("element", "wall", "touching"):
            field("wall_pairs." + name, r.counted(4))
        for name in ("normal_force", "shear_force"):
            field("wall_pairs." + name, r.counted(8))
        for _ in range(r.u64()):
            slot = r.counted(1).decode("utf-8", "replace")
            field("history." + slot, r.counted(8) + r.counted(8))
        for i in range(r.u64()):
            kind = r.counted(1).decode("utf-8", "replace")
            field("engine.%d.%s.parameters" % (i, kind), r.counted(1))
            field("engine.%d.%s.state" % (i, kind), r.counted(1))
        field("runner", r.counted(1))
        r.take(8)  # the checksum, which differs whenever anything else does
        return out if r.at == len(data) else None
    except (ValueError, OverflowError):
        return None


def describe(relpath, data):
    """The manifest entry of one normalised file (without where it is stored)."""
    entry = {"sha256": sha256(data), "bytes": len(data)}
    if relpath.endswith(".vtp"):
        arrays = vtp_arrays(data)
        if arrays is not None:
            entry["arrays"] = arrays
    elif relpath.endswith(".state"):
        sections = state_sections(data)
        if sections is not None:
            entry["sections"] = sections
    return entry


# --- naming a difference -----------------------------------------------------------------------

def _short(value, limit=80):
    text = json.dumps(value) if not isinstance(value, str) else value
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _json_paths(ref, new, path, out):
    if isinstance(ref, dict) and isinstance(new, dict):
        for key in ref:
            sub = "%s.%s" % (path, key) if path else key
            if key not in new:
                out.append("key '%s' is gone (reference %s)" % (sub, _short(ref[key])))
            else:
                _json_paths(ref[key], new[key], sub, out)
        for key in new:
            if key not in ref:
                sub = "%s.%s" % (path, key) if path else key
                out.append("key '%s' is new (not in the reference): %s" % (sub, _short(new[key])))
        if not out and list(ref) != list(new):
            out.append("keys of '%s' in another order: %s" % (path or "(top)", ", ".join(new)))
        return
    if isinstance(ref, list) and isinstance(new, list):
        for i, (a, b) in enumerate(zip(ref, new)):
            _json_paths(a, b, "%s[%d]" % (path, i), out)
        if len(ref) != len(new):
            out.append("'%s' has %d entries, the reference %d" % (path, len(new), len(ref)))
        return
    # Compare the JSON texts, not the values: 1 and 1.0 differ in the file.
    if json.dumps(ref) != json.dumps(new) or type(ref) is not type(new):
        out.append("key '%s': reference %s, now %s" % (path, _short(ref), _short(new)))


def explain_json(ref_bytes, new_bytes, limit=8):
    try:
        ref, new = json.loads(ref_bytes), json.loads(new_bytes)
    except ValueError as e:
        return ["not JSON any more (%s)" % e]
    out = []
    _json_paths(ref, new, "", out)
    if not out:
        return ["same keys and values, other text (formatting): " + explain_lines(ref_bytes, new_bytes)[0]]
    more = len(out) - limit
    return out[:limit] + (["... and %d more differences" % more] if more > 0 else [])


def explain_lines(ref_bytes, new_bytes):
    ref, new = ref_bytes.decode("utf-8").split("\n"), new_bytes.decode("utf-8").split("\n")
    for i, (a, b) in enumerate(zip(ref, new)):
        if a != b:
            return ["line %d: reference '%s', now '%s'" % (i + 1, _short(a), _short(b))]
    return ["%d lines, the reference %d" % (len(new), len(ref))]


def explain_csv(ref_bytes, new_bytes):
    """The first differing row and column. '#' lines (assembly files) are compared as lines; the
    first other line is the header."""
    ref, new = ref_bytes.decode("utf-8").split("\n"), new_bytes.decode("utf-8").split("\n")
    header = None
    differing = 0
    first = None
    for i, (a, b) in enumerate(zip(ref, new)):
        if a.startswith("#") or b.startswith("#") or header is None:
            if a != b and first is None:
                what = "header" if header is None and not a.startswith("#") else "comment"
                first = "line %d (%s): reference '%s', now '%s'" % (i + 1, what, _short(a), _short(b))
                if what == "header":
                    ra, nb = a.split(","), b.split(",")
                    gone = [c for c in ra if c not in nb]
                    added = [c for c in nb if c not in ra]
                    first += "; columns gone: %s; new: %s" % (gone or "none", added or "none")
            if header is None and not a.startswith("#"):
                header = a.split(",")
            continue
        if a == b:
            continue
        differing += 1
        if first is None and (a == "" or b == ""):
            first = ("line %d: a row the reference does not have (%s = %s)" % (i + 1, header[0], b.split(",")[0])
                     if a == "" else
                     "line %d: the reference's row (%s = %s) is missing" % (i + 1, header[0], a.split(",")[0]))
        if first is None:
            fa, fb = a.split(","), b.split(",")
            cols = [j for j in range(max(len(fa), len(fb))) if j >= len(fa) or j >= len(fb) or fa[j] != fb[j]]
            j = cols[0]
            name = header[j] if j < len(header) else "#%d" % (j + 1)
            first = "line %d (row %s = %s), column '%s': reference %s, now %s" % (
                i + 1, header[0], fb[0] if fb else "?", name, fa[j] if j < len(fa) else "(none)",
                fb[j] if j < len(fb) else "(none)")
            if len(cols) > 1:
                first += " (and %d more columns of that row)" % (len(cols) - 1)
    out = [first] if first else []
    if differing > 1:
        out.append("%d data rows differ" % differing)
    if len(ref) != len(new):
        out.append("%d lines, the reference %d" % (len(new), len(ref)))
    return out or ["other bytes (line ends?)"]


def explain(relpath, ref_entry, ref_bytes, new_entry, new_bytes):
    """Lines naming what differs between a file and its reference. ref_bytes is None when only the
    hash of the reference is stored."""
    if ref_bytes is not None:
        if relpath.endswith(".json"):
            return explain_json(ref_bytes, new_bytes)
        if relpath.endswith(".csv"):
            return explain_csv(ref_bytes, new_bytes)
        return explain_lines(ref_bytes, new_bytes)
    for kind in ("arrays", "sections"):
        ref_parts, new_parts = ref_entry.get(kind), new_entry.get(kind)
        if ref_parts and new_parts:
            differ = [k for k in ref_parts if k in new_parts and new_parts[k] != ref_parts[k]]
            gone = [k for k in ref_parts if k not in new_parts]
            added = [k for k in new_parts if k not in ref_parts]
            out = []
            for what, keys in (("differ", differ), ("gone", gone), ("new", added)):
                if keys:
                    out.append("%s %s: %s" % (kind, what, ", ".join(keys)))
            return out or ["same %s, other bytes" % kind]
    return ["binary content differs (sha256 %s..., %d bytes; reference %s..., %d bytes)" % (
        new_entry["sha256"][:12], new_entry["bytes"], ref_entry["sha256"][:12], ref_entry["bytes"])]
