#!/usr/bin/python3
"""The architecture, checked: every file in src/<room>/ includes only its own room and the
rooms below it (the order of DESIGN.md's map and README's "Where things are"), every header
(and every source without one) says what it holds in its first comment, and no room holds more
than a fifth of src/'s lines. Prints what breaks a rule, one line each; exits 1 if anything
does. Usage: check_rooms.py [SRC_DIR]"""
import os
import re
import sys

# Lowest first; rooms of one level may not include each other.
LEVELS = [
    ["core"],
    ["volume"],
    ["contours"],
    ["dicom", "surface"],
    ["strokes", "lines"],
    ["render"],
    ["metrics", "io"],
    ["scene"],
    ["pipeline"],
    ["figure", "batch", "view", "gauge"],
    ["cli", "python"],
]
LEVEL = {room: n for n, rooms in enumerate(LEVELS) for room in rooms}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/[^"]+"')


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "src")
    problems, lines_of = [], {}
    for room in sorted(os.listdir(src)):
        folder = os.path.join(src, room)
        if not os.path.isdir(folder):
            continue
        if room not in LEVEL:
            problems.append(f"src/{room}/: a room that scripts/check_rooms.py does not place")
            continue
        for name in sorted(os.listdir(folder)):
            if not name.endswith((".h", ".cpp")):
                continue
            path = os.path.join(folder, name)
            with open(path, encoding="utf-8") as f:
                text = f.read().splitlines()
            lines_of[room] = lines_of.get(room, 0) + len(text)
            header = os.path.splitext(path)[0] + ".h"
            if (name.endswith(".h") or not os.path.exists(header)) and not (
                    text and text[0].startswith("//")):
                problems.append(f"src/{room}/{name}: its first line should say what it holds (a // comment)")
            for number, line in enumerate(text, 1):
                m = INCLUDE.match(line)
                if not m or m.group(1) == room or m.group(1) not in LEVEL:
                    continue
                if LEVEL[m.group(1)] >= LEVEL[room]:
                    problems.append(f"src/{room}/{name}:{number}: includes {m.group(1)}/, "
                                    f"which is not below {room}/ ({line.strip()})")
    total = sum(lines_of.values())
    for room, n in sorted(lines_of.items()):
        if 5 * n > total:
            problems.append(f"src/{room}/: {n} of src/'s {total} lines, more than a fifth")
    for p in problems:
        print(p)
    print(f"check_rooms: {len(lines_of)} rooms, {total} lines, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
