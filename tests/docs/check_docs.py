#!/usr/bin/env python3
"""Checks that the documentation's commands, paths and links still match the product.

The docs are README.md and docs/*.md. For every command in a ```sh block, and for every inline
`code` span that starts with a script or program of ours:
  - the script (scripts/*.sh) or program (build/<preset>/bin/NAME, or a bare NAME that is in the
    build's bin directory) exists;
  - every --option it uses appears in that program's --help output (scripts without --help: in
    the script's own text; launch.sh's options after `--` go to blackboard_server, bbctl's after
    its subcommand to that subcommand's --help, and the subcommand must be one bbctl lists);
  - every repository path it names exists.
Every ```json block must parse. Inline code spans that are repository paths must exist. Every
relative Markdown link in the docs and in the other README files must name an existing file,
and its #anchor a heading (or <a id>) of that file.

Blocks may carry a directive on the line before their fence:
  <!-- docs-check: file PATH -->   the json block is a file the reader saves as PATH
  <!-- docs-check: run -->         each command of the sh block is run for real (exit 0), in a
                                   scratch copy of the repository (symlinks) holding those files
Programs come from --bin, else $MKP_BIN_DIR (set by ctest), else build/release/bin.
Exit 0: all good; 1: something in the docs is out of date (each problem on one line,
FILE:LINE: ...); 2: bad usage.
"""
import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

DOCS = ["README.md", "docs/*.md"]
# Markdown files whose links are checked (besides DOCS).
LINKED = ["*/README.md"]
# Commands the docs may use that are not ours; their options are not checked.
EXTERNAL = {"cd", "ls", "cat", "git", "ssh", "mpirun", "sbatch", "srun", "npm", "ctest", "cmake",
            "xargs", "clang-format", "python3", "sudo", "nice", "time", "env", "xdg-open",
            "firefox", "chromium", "curl", "echo", "export", "kill", "ps"}
# Launchers whose argument list holds one of our programs further on.
LAUNCHERS = {"mpirun", "srun", "nice", "time", "env", "sudo", "xargs", "python3"}
# Words the docs use as placeholders; a path holding one is not checked.
PLACEHOLDERS = {"NAME", "FILE", "DIR", "SCENE", "STUDY", "TARGET", "BINARY", "AGENT", "HOSTS",
                "OUT", "SEED", "FAMILY", "CLASS", "SET", "X", "Y", "Z", "N", "K", "S", "T", "A",
                "HOST", "PRESET", "COMMAND"}


class Problems:
    def __init__(self):
        self.items = []

    def add(self, where, message):
        self.items.append(f"{where}: {message}")


def expand(root, patterns):
    import glob
    out = []
    for pattern in patterns:
        for path in sorted(glob.glob(os.path.join(root, pattern))):
            rel = os.path.relpath(path, root)
            if rel.split(os.sep)[0] in ("build", "runs", "node_modules") or "node_modules" in rel:
                continue
            if rel not in out:
                out.append(rel)
    return out


# ---- Markdown ---------------------------------------------------------------------------------

FENCE = re.compile(r"^(\s*)```\s*([\w+-]*)\s*$")
DIRECTIVE = re.compile(r"^\s*<!--\s*docs-check:\s*(.*?)\s*-->\s*$")


def blocks_and_prose(text):
    """Yields ('block', lang, directive, first_line, lines) and ('prose', line_no, line)."""
    lines = text.split("\n")
    i = 0
    directive = None
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m:
            lang, start, body = m.group(2), i + 1, []
            i += 1
            while i < len(lines) and not FENCE.match(lines[i]):
                body.append(lines[i])
                i += 1
            yield ("block", lang, directive, start + 1, body)
            directive = None
            i += 1
            continue
        d = DIRECTIVE.match(lines[i])
        if d:
            directive = d.group(1)
        elif lines[i].strip():
            directive = None
            yield ("prose", i + 1, lines[i])
        i += 1


def slug(heading):
    """GitHub's anchor for a heading."""
    text = re.sub(r"<[^>]+>", "", heading).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(text):
    found, seen = set(), {}
    for kind, *rest in blocks_and_prose(text):
        if kind != "prose":
            continue
        _, line = rest
        m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            found.add(s if n == 0 else f"{s}-{n}")
        for a in re.finditer(r'<a\s+(?:id|name)="([^"]+)"', line):
            found.add(a.group(1))
    return found


LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def check_links(root, rel, text, problems, anchor_cache):
    here = os.path.dirname(rel)
    n = 0
    for kind, *rest in blocks_and_prose(text):
        if kind != "prose":
            continue
        line_no, line = rest
        line = re.sub(r"`[^`]*`", "", line)
        for m in LINK.finditer(line):
            target = m.group(1)
            if re.match(r"^[a-z]+:", target):
                continue
            n += 1
            path, _, anchor = target.partition("#")
            dest = os.path.normpath(os.path.join(here, path)) if path else rel
            where = f"{rel}:{line_no}"
            if not os.path.exists(os.path.join(root, dest)):
                problems.add(where, f"link to '{target}': {dest} does not exist")
                continue
            if anchor and dest.endswith(".md"):
                if dest not in anchor_cache:
                    with open(os.path.join(root, dest), encoding="utf-8") as f:
                        anchor_cache[dest] = anchors(f.read())
                if anchor not in anchor_cache[dest]:
                    problems.add(where, f"link to '{target}': no heading or anchor '#{anchor}' in {dest}")
    return n


# ---- Commands ---------------------------------------------------------------------------------

class Checker:
    def __init__(self, root, bin_dir, problems):
        self.root, self.bin, self.problems = root, bin_dir, problems
        self.help_cache = {}
        self.created = {}  # path -> content, files the docs tell the reader to write
        self.top = {e for e in os.listdir(root) if not e.startswith(".") and e not in ("build", "runs")}
        self.top.add(".ci")
        self.counts = {"commands": 0, "options": 0, "paths": 0, "runs": 0}

    # What a program accepts.
    def help_text(self, program):
        if program in self.help_cache:
            return self.help_cache[program]
        kind, path = program
        env = dict(os.environ, MKP_BIN_DIR=self.bin)
        text = ""
        if kind == "bin":
            text = self.run_help([path, "--help"], env)
        elif kind == "script":
            with open(path, encoding="utf-8") as f:
                source = f.read()
            # A script that answers --help (in its option loop) is asked; one that does not
            # (main.sh, setup.sh, test.sh, tidy.sh) would do its work, so its own text is read.
            if re.search(r"(^|[|\s(])--help\)", source) or re.search(r'"\$1" == --help', source):
                text = self.run_help(["bash", path, "--help"], env) + "\n" + source
            else:
                text = source
            if os.path.basename(path) == "main.sh":  # main.sh SCENE [solve.sh options]
                text += self.help_text(("script", os.path.join(self.root, "scripts/solve.sh")))
        elif kind == "python":
            text = self.run_help([sys.executable, path, "--help"], env)
        self.help_cache[program] = text
        return text

    def run_help(self, argv, env):
        try:
            r = subprocess.run(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL, timeout=30)
            return r.stdout.decode("utf-8", "replace")
        except (OSError, subprocess.TimeoutExpired) as e:
            return f"<{argv[0]} --help failed: {e}>"

    def resolve(self, token):
        """('bin'|'script'|'python', path), 'external', or None when it is no program."""
        t = token[2:] if token.startswith("./") else token
        if re.match(r"^scripts/[\w./-]*[\w]$", t) or t.startswith("tests/") and t.endswith(".py"):
            kind = "python" if t.endswith(".py") else "script"
            return (kind, os.path.join(self.root, t))
        m = re.match(r"^build/[\w-]+/bin/([\w.-]+)$", t)
        if m and not self.is_placeholder_path(t):
            return ("bin", os.path.join(self.bin, m.group(1)))
        if re.match(r"^[\w.-]+$", t) and os.path.isfile(os.path.join(self.bin, t)):
            return ("bin", os.path.join(self.bin, t))
        if t in EXTERNAL:
            return "external"
        return None

    def is_placeholder_path(self, token):
        if re.search(r"[<>{}*?…$]|\.\.\.", token):
            return True
        words = re.split(r"[/_.\-]", token)
        return any(w in PLACEHOLDERS for w in words)

    def check_path(self, token, where):
        t = token.rstrip(",;:)")
        t = t[2:] if t.startswith("./") else t
        if "/" not in t or t.split("/")[0] not in self.top or self.is_placeholder_path(t):
            return
        self.counts["paths"] += 1
        if t.rstrip("/") in self.created or os.path.exists(os.path.join(self.root, t)):
            return
        self.problems.add(where, f"'{t}' does not exist in the repository")

    def tokens(self, line):
        lex = shlex.shlex(line, posix=True, punctuation_chars=";&|()<>")
        lex.whitespace_split = True
        lex.commenters = "#"
        try:
            return list(lex)
        except ValueError:
            return shlex.split(line, comments=True) if line else []

    def simple_commands(self, tokens):
        cmd = []
        for t in tokens:
            if set(t) <= set(";&|()"):  # a control operator ends the simple command
                if cmd:
                    yield cmd
                cmd = []
            else:
                cmd.append(t)
        if cmd:
            yield cmd

    def check_command(self, words, where, inline=False):
        # Placeholder brackets and alternatives ("[--seed S]", "lockstep|realtime") are the docs'
        # own shorthand, not shell: drop them before reading the words.
        words = [w.strip("[]") for w in words]
        words = [w for w in words if w and w not in ("...", "…") and not w.endswith("...]")]
        while words and re.match(r"^[A-Z_][A-Z0-9_]*=", words[0]):
            words = words[1:]
        if not words:
            return
        if words[0] == "bash" and len(words) > 1:
            words = words[1:]
        program = self.resolve(words[0])
        if program is None:
            if not inline:
                self.problems.add(where, f"'{words[0]}' is neither one of our scripts or programs nor a known command")
            return
        if program == "external":
            if words[0] in LAUNCHERS:
                for i in range(1, len(words)):
                    p = self.resolve(words[i])
                    if isinstance(p, tuple):
                        for w in words[1:i]:
                            self.check_path(w, where)
                        return self.check_command(words[i:], where, inline)
            for w in words[1:]:
                self.check_path(w, where)
            return
        self.counts["commands"] += 1
        kind, path = program
        if not (os.path.isfile(path) and (kind != "bin" or os.access(path, os.X_OK))):
            place = "the build" if kind == "bin" else "the repository"
            self.problems.add(where, f"'{words[0]}' is not in {place} ({path})")
            return
        args = words[1:]
        name = os.path.basename(path)
        if name == "bbctl":
            return self.check_bbctl(program, args, where)
        help_text = self.help_text(program)
        for i, a in enumerate(args):
            if a == "--":
                if name == "launch.sh":
                    server = self.resolve("build/release/bin/blackboard_server")
                    self.check_options(server, args[i + 1:], where)
                    return
                break
            self.check_arg(a, help_text, name, where)

    def check_options(self, program, args, where):
        text = self.help_text(program)
        for a in args:
            self.check_arg(a, text, os.path.basename(program[1]), where)

    def check_arg(self, a, help_text, name, where):
        if a.startswith("--") and len(a) > 2 and re.match(r"^--[A-Za-z]", a):
            option = a.split("=", 1)[0]
            self.counts["options"] += 1
            if not re.search(r"(?<![\w-])" + re.escape(option) + r"(?![\w-])", help_text):
                self.problems.add(where, f"{name} has no option {option} (not in its --help)")
        else:
            for part in a.split("|"):
                m = re.match(r"^build/[\w-]+/bin/([\w.-]+)$", part)
                if m and not self.is_placeholder_path(part):
                    self.counts["paths"] += 1
                    if not os.path.isfile(os.path.join(self.bin, m.group(1))):
                        self.problems.add(where, f"'{part}' is not in the build ({self.bin})")
                else:
                    self.check_path(part, where)

    def check_bbctl(self, program, args, where):
        main_help = self.help_text(program)
        subcommands = set(re.findall(r"^  ([a-z][\w-]*)\s", main_help.split("Subcommands:")[-1], re.M)) \
            if "Subcommands:" in main_help else set()
        i, sub = 0, None
        while i < len(args):
            a = args[i]
            if a.startswith("--"):
                self.check_arg(a, main_help, "bbctl", where)
                i += 2 if a in ("--session", "--timeout") else 1
                continue
            sub = a
            break
        if sub is None or sub in PLACEHOLDERS:
            return
        if sub not in subcommands:
            self.problems.add(where, f"bbctl has no subcommand '{sub}' (it has: {', '.join(sorted(subcommands))})")
            return
        sub_help = self.help_text(("bin-sub", (program[1], sub)))
        for a in args[i + 1:]:
            self.check_arg(a, sub_help, f"bbctl {sub}", where)

    def run_help_sub(self, key):
        path, sub = key
        return self.run_help([path, "--session", "docs_check", sub, "--help"],
                             dict(os.environ, MKP_BIN_DIR=self.bin))

    # A sh block: its commands.
    def sh_block(self, rel, first_line, body):
        joined, start = [], None
        for k, line in enumerate(body):
            if start is None:
                start, acc = first_line + k, ""
            if line.rstrip().endswith("\\"):
                acc += line.rstrip()[:-1] + " "
                continue
            acc += line
            joined.append((start, acc))
            start = None
        last = None  # the program of the last command, which a comment line below may go on about
        for line_no, line in joined:
            where = f"{rel}:{line_no}"
            for k, cmd in enumerate(self.simple_commands(self.tokens(line))):
                self.check_command(cmd, where)
                if k == 0:
                    words = [w for w in cmd if not re.match(r"^[A-Z_][A-Z0-9_]*=", w)]
                    words = words[1:] if words[:1] == ["bash"] else words
                    p = self.resolve(words[0]) if words else None
                    last = p if isinstance(p, tuple) else None
            # Options a comment names ("# --solve none; --lockstep: until solved") are that
            # command's options too.
            comment = re.split(r"(?:^|\s)#", line, maxsplit=1)
            if len(comment) == 2 and last and os.path.isfile(last[1]):
                text = self.help_text(last)
                if os.path.basename(last[1]) == "launch.sh":
                    text += self.help_text(self.resolve("build/release/bin/blackboard_server"))
                for option in re.findall(r"(?<![\w-])--[A-Za-z][\w-]*", comment[1]):
                    self.check_arg(option, text, os.path.basename(last[1]), where)
        return joined

    def inline(self, rel, line_no, line):
        for m in re.finditer(r"`([^`]+)`", line):
            span = m.group(1).strip()
            first = span.split()[0] if span.split() else ""
            where = f"{rel}:{line_no}"
            program = self.resolve(first)
            if len(span.split()) == 1:
                if not span.startswith("-"):  # a lone --option names no program to ask
                    self.check_arg(span, "", "", where)
            elif isinstance(program, tuple):
                try:
                    words = shlex.split(span, comments=False)
                except ValueError:
                    words = span.split()
                self.check_command(words, where, inline=True)
            elif first == "bash":
                self.check_command(span.split(), where, inline=True)


def sandbox(root, created):
    """A scratch copy of the repository: symlinks to its entries, real scenes/ and runs/."""
    box = tempfile.mkdtemp(prefix="mkp_docs_")
    for entry in os.listdir(root):
        if entry in ("build", "runs", "scenes", ".git"):
            continue
        os.symlink(os.path.join(root, entry), os.path.join(box, entry))
    os.mkdir(os.path.join(box, "scenes"))
    for entry in os.listdir(os.path.join(root, "scenes")):
        os.symlink(os.path.join(root, "scenes", entry), os.path.join(box, "scenes", entry))
    for path, content in created.items():
        dest = os.path.join(box, path)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        if os.path.islink(dest):
            os.unlink(dest)
        with open(dest, "w", encoding="utf-8") as f:
            f.write(content)
    return box


def main():
    ap = argparse.ArgumentParser(description="Checks the docs' commands, paths and links against the repository and the build.")
    ap.add_argument("--root", help="repository root (default: two levels above this script)")
    ap.add_argument("--bin", help="the build's bin directory (default: $MKP_BIN_DIR, else build/release/bin)")
    ap.add_argument("--no-run", action="store_true", help="do not run the blocks marked <!-- docs-check: run -->")
    ap.add_argument("--verbose", action="store_true", help="print every command run")
    opts = ap.parse_args()
    root = os.path.abspath(opts.root or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    bin_dir = os.path.abspath(opts.bin or os.environ.get("MKP_BIN_DIR") or os.path.join(root, "build/release/bin"))
    if not os.path.isdir(bin_dir):
        print(f"check_docs: no build in {bin_dir} (build first, or give --bin)", file=sys.stderr)
        return 2
    t0 = time.monotonic()
    problems = Problems()
    checker = Checker(root, bin_dir, problems)
    orig_help = checker.help_text

    def help_text(program):
        if program[0] == "bin-sub":
            if program not in checker.help_cache:
                checker.help_cache[program] = checker.run_help_sub(program[1])
            return checker.help_cache[program]
        return orig_help(program)
    checker.help_text = help_text

    docs = expand(root, DOCS)
    texts = {}
    for rel in docs:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            texts[rel] = f.read()
    # First the files the docs create, so that commands may name them.
    for rel, text in texts.items():
        for kind, *rest in blocks_and_prose(text):
            if kind == "block":
                lang, directive, first_line, body = rest
                if lang == "json":
                    content = "\n".join(body) + "\n"
                    try:
                        json.loads(content)
                    except ValueError as e:
                        problems.add(f"{rel}:{first_line}", f"json block does not parse: {e}")
                    if directive and directive.startswith("file "):
                        checker.created[directive[5:].strip()] = content
    runs = []
    for rel, text in texts.items():
        for kind, *rest in blocks_and_prose(text):
            if kind == "block":
                lang, directive, first_line, body = rest
                if lang in ("sh", "bash", "shell"):
                    joined = checker.sh_block(rel, first_line, body)
                    if directive == "run":
                        runs += [(f"{rel}:{n}", line) for n, line in joined if line.strip() and not line.strip().startswith("#")]
            else:
                line_no, line = rest
                checker.inline(rel, line_no, line)
    links = 0
    anchor_cache = {}
    for rel in expand(root, DOCS + LINKED):
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            links += check_links(root, rel, f.read(), problems, anchor_cache)

    if runs and not opts.no_run:
        box = sandbox(root, checker.created)
        try:
            env = dict(os.environ, MKP_BIN_DIR=bin_dir)
            for where, line in runs:
                checker.counts["runs"] += 1
                if opts.verbose:
                    print(f"check_docs: running {line.strip()}")
                t = time.monotonic()
                try:
                    r = subprocess.run(["bash", "-c", line], cwd=box, env=env, stdin=subprocess.DEVNULL,
                                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=300)
                    out, code = r.stdout.decode("utf-8", "replace"), r.returncode
                except subprocess.TimeoutExpired:
                    out, code = "", "timeout (300 s)"
                if code != 0:
                    tail = "\n    ".join(out.strip().splitlines()[-8:])
                    problems.add(where, f"'{line.strip()}' exited {code}:\n    {tail}")
                elif opts.verbose:
                    print(f"check_docs:   ok in {time.monotonic() - t:.1f} s")
        finally:
            shutil.rmtree(box, ignore_errors=True)

    for p in problems.items:
        print(p)
    c = checker.counts
    print(f"check_docs: {len(docs)} pages, {c['commands']} commands, {c['options']} options, "
          f"{c['paths']} paths, {links} links checked, {c['runs']} commands run; "
          f"{len(problems.items)} problems ({time.monotonic() - t0:.1f} s)")
    return 1 if problems.items else 0


if __name__ == "__main__":
    sys.exit(main())
