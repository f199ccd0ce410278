"""What the flow scripts (grid_study.py, wake_profiles.py) read from a flapfsi run folder's
case.toml: its keys, and the lattice spacing h in body diameters."""
import os


def case_values(folder, tool):
    """{"section.key": "value"} of FOLDER/case.toml (flat TOML: sections, key = value, comments).
    The flapfsi command writes every resolved key there, so the scripts need no defaults."""
    path = os.path.join(folder, "case.toml")
    if not os.path.isfile(path):
        raise SystemExit(f"{tool}: {path} is missing; expected a finished `flapfsi run` of a flow case")
    out, sec = {"__path__": path}, ""
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line.startswith("[") and line.endswith("]"):
                sec = line[1:-1].strip()
            elif "=" in line:
                k, v = (s.strip() for s in line.split("=", 1))
                out[f"{sec}.{k}"] = v.strip('"')
    return out


def value(values, key, tool):
    if key not in values:
        raise SystemExit(f"{tool}: {values['__path__']} has no {key}")
    return values[key]


def h_over_diameter(values, tool):
    """The shortest box side / flow.cells, divided by the body's diameter (2 flow_body.radius)."""
    dim = int(value(values, "flow.dim", tool))
    sides = [float(value(values, f"flow.{a}_max", tool)) - float(value(values, f"flow.{a}_min", tool))
             for a in "xyz"[:dim]]
    cells = int(value(values, "flow.cells", tool))
    return min(sides) / cells / (2.0 * float(value(values, "flow_body.radius", tool)))
