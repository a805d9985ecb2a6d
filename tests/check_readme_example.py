#!/usr/bin/env python3
"""The C example in README.md (the ```c block after <!-- readme-example -->)
compiles against the built library and runs.

usage: check_readme_example.py README.md BUILD_DIR
"""
import os
import re
import subprocess
import sys
import tempfile


def main():
    readme, build = sys.argv[1], os.path.abspath(sys.argv[2])
    text = open(readme).read()
    m = re.search(r"<!-- readme-example -->\s*```c\n(.*?)```", text, flags=re.S)
    if not m:
        print("README.md has no ```c block after <!-- readme-example -->")
        return 1
    src_root = os.path.dirname(os.path.abspath(readme))
    with tempfile.TemporaryDirectory() as tmp:
        c_file = os.path.join(tmp, "example.c")
        exe = os.path.join(tmp, "example")
        open(c_file, "w").write(m.group(1))
        cc = os.environ.get("CC", "cc")
        # a sanitized libvrc needs the program built with the same runtime
        sanitize = os.environ.get("VRC_SANITIZE", "none")
        extra = [] if sanitize in ("", "none") else ["-fsanitize=" + sanitize]
        cmd = [cc] + extra + ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic",
               "-I", os.path.join(src_root, "include"), "-I", os.path.join(src_root, "include", "vrc"),
               "-I", os.path.join(build, "include"),
               "-I", os.path.join(build, "include", "vrc"),
               c_file, "-o", exe, "-L", os.path.join(build, "lib"), "-lvrc",
               "-Wl,-rpath," + os.path.join(build, "lib")]
        print(" ".join(cmd))
        subprocess.run(cmd, check=True)
        run = subprocess.run([exe], cwd=tmp, capture_output=True, text=True)
        print(run.stdout, run.stderr)
        if run.returncode != 0:
            print(f"the README example exited with {run.returncode}")
            return 1
        if not os.path.exists(os.path.join(tmp, "head.png")):
            print("the README example did not write head.png")
            return 1
    print("README example OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
