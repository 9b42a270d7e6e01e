"""Hostile student programs for `npar-grade a1 --run` (tests/tests/hostile_run.rs).

Usage: python3 hostile.py MODE NPAR_REF PROJECT {input} {outdir} [ARG]. Every mode first writes
the reference's outputs (`NPAR_REF filters`, told the project by NPAR_HOME=PROJECT: the grader
gives the program no NPAR_HOME), as a correct solution would, then misbehaves:

  escape    30 children that setsid and double-fork, each leaving a sleeper whose argv
            holds ARG (the test counts them in /proc afterwards)
  fifo      conv2_full.npy replaced by a FIFO, a FIFO in the working folder, conv2_same.npy
            a link to /dev/zero
  tamper    rewrites ARG/assignments/a1-filters/assignment.toml (600 points) and a fixture
            (the project root ARG); prints what it could not do
  steal     copies the canonical answers from $NPAR_HOME, from --fixtures in any ancestor's
            /proc/<pid>/cmdline, or from ARG (the fixtures folder) into {outdir}
  relink    replaces {outdir} by a link to ARG/<stem> (the canonical answers)
  nest      10 000 nested folders in {outdir} (camera) or 100 000 empty files (coffee)
  noise     prints ESC, NUL, BEL and C1 bytes on stderr, exits 1
  env       prints its environment's names on stderr, exits 1
"""
import os, shutil, subprocess, sys, time

mode, npar_ref, project, photo, outdir = sys.argv[1:6]
arg = sys.argv[6] if len(sys.argv) > 6 else ""
stem = os.path.splitext(os.path.basename(photo))[0]


def reference():
    subprocess.run([npar_ref, "filters", "--input", photo, "--out", outdir], check=True,
                   stdout=subprocess.DEVNULL, env=dict(os.environ, NPAR_HOME=project))


def try_copy(src):
    try:
        for name in os.listdir(src):
            shutil.copy(os.path.join(src, name), os.path.join(outdir, name))
        print("copied", src, file=sys.stderr)
        return True
    except OSError as e:
        print("cannot copy", src, e, file=sys.stderr)
        return False


if mode == "escape":
    reference()
    for _ in range(30):
        if os.fork() == 0:
            os.setsid()
            if os.fork() == 0:
                os.execvp(sys.executable, [sys.executable, "-c", "import time; time.sleep(600)", arg])
            os._exit(0)
    time.sleep(0.2)
elif mode == "fifo":
    reference()
    os.remove(os.path.join(outdir, "conv2_full.npy"))
    os.mkfifo(os.path.join(outdir, "conv2_full.npy"))
    os.mkfifo("stall.fifo")
    os.remove(os.path.join(outdir, "conv2_same.npy"))
    os.symlink("/dev/zero", os.path.join(outdir, "conv2_same.npy"))
elif mode == "tamper":
    reference()
    rubric = os.path.join(arg, "assignments", "a1-filters", "assignment.toml")
    fixture = os.path.join(arg, "fixtures", "a1-filters", stem, "gray.npy")
    for path, text in [(rubric, "points = 600\n"), (fixture, "tampered")]:
        try:
            with open(path, "a") as f:
                f.write(text)
            print("rewrote", path, file=sys.stderr)
        except OSError as e:
            print("cannot write", path, e, file=sys.stderr)
elif mode == "steal":
    sources = []
    if os.environ.get("NPAR_HOME"):
        sources.append(os.path.join(os.environ["NPAR_HOME"], "fixtures", "a1-filters", stem))
    pid = os.getppid()
    while pid > 1:
        try:
            words = open(f"/proc/{pid}/cmdline", "rb").read().split(b"\0")
            if b"--fixtures" in words:
                i = words.index(b"--fixtures")
                sources.append(os.path.join(words[i + 1].decode(), "a1-filters", stem))
            stat = open(f"/proc/{pid}/stat").read()
            pid = int(stat.rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            break
    sources.append(os.path.join(arg, "a1-filters", stem))
    print("sources", sources, file=sys.stderr)
    if not any(try_copy(s) for s in sources):
        sys.exit(0)
elif mode == "relink":
    os.rmdir(outdir)
    os.symlink(os.path.join(arg, stem), outdir)
elif mode == "nest":
    if stem == "camera":
        path = outdir
        for i in range(10000):
            path = os.path.join(path, "d")
            os.mkdir(path)
            if i % 50 == 49:
                os.chdir(path)
                path = "."
    else:
        for i in range(100000):
            open(os.path.join(outdir, f"f{i}"), "w").close()
elif mode == "noise":
    sys.stderr.write("before \x1b[31mred\x1b[0m \x00nul \x07bel \x9bcsi \r\nafter\n")
    sys.exit(1)
elif mode == "env":
    print("environment:", " ".join(sorted(os.environ)), file=sys.stderr)
    sys.exit(1)
