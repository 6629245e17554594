#!/usr/bin/env python3
"""The documentation against the program it documents.

    python3 tests/docs/docs_test.py RADIOSITY_PROGRAM REPOSITORY_ROOT

Checks, each of which fails with the missing names listed:
  (a) every subcommand that `radiosity --help` lists has a section in docs/cli.md, and every
      option that the subcommand's own `--help` prints appears (in a code span) in that section;
  (b) every key the job-spec reader accepts (top-level keys, nested keys, component kinds, the
      component names and their parameters, the glTF region keys), taken from the C++ sources
      that read them, appears in a code span of docs/job-spec.md;
  (c) README.md has at most 150 lines, and every relative link in README.md and docs/**/*.md
      resolves to an existing file (and, for a link into a Markdown file, an existing heading).
Each extraction must find a plausible number of names, so that a change of the sources' shape
cannot make the test pass on nothing. Standard library only.
"""

import pathlib
import re
import subprocess
import sys
import unittest

PROGRAM = None  # the built radiosity executable
ROOT = None     # the repository root

README_MAX_LINES = 150

# Documents written in another change that the README and the docs already link to: a link to
# one of these that does not exist yet is reported, not failed. Remove a name once it exists.
PENDING_DOCUMENTS: set = set()

OPTION = re.compile(r"(?<![\w=/-])(--[a-z][a-z0-9-]*|-h)(?![\w-])")


def run_help(*args):
    result = subprocess.run([PROGRAM, *args, "--help"] if args else [PROGRAM, "--help"],
                            capture_output=True, text=True, timeout=60)
    if result.returncode != 0:
        raise AssertionError(f"{PROGRAM} {' '.join(args)} --help exited {result.returncode}: {result.stderr}")
    return result.stdout


def subcommands(main_help):
    """The subcommands of the 'commands:' block: '  bake SCENE ...', '  status|cancel ID ...'."""
    names = []
    in_block = False
    for line in main_help.splitlines():
        if line.strip() == "commands:":
            in_block = True
            continue
        if in_block:
            if not line.strip():
                break
            first = line.split()[0]
            names.extend(n for n in first.split("|") if n not in names)
    return names


def options_in(help_text):
    return sorted(set(OPTION.findall(help_text)))


def without_code_blocks(text):
    """Markdown text with fenced code blocks blanked (their line count kept)."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            out.append("")
            continue
        out.append("" if fenced else line)
    return "\n".join(out)


def code_spans(text):
    """The contents of the inline code spans outside fenced blocks."""
    return re.findall(r"`([^`\n]+)`", without_code_blocks(text))


def sections(markdown):
    """(heading, body) for each '## ' section."""
    parts = re.split(r"(?m)^## ", without_code_blocks(markdown))
    return [(p.splitlines()[0], p) for p in parts[1:]]


def slug(heading):
    """GitHub's anchor for a heading: lower case, punctuation but '-' and '_' dropped, spaces to '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(markdown):
    found, seen = set(), {}
    for line in without_code_blocks(markdown).splitlines():
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        base = slug(m.group(1))
        n = seen.get(base, 0)
        seen[base] = n + 1
        found.add(base if n == 0 else f"{base}-{n}")
    return found


class CliOptions(unittest.TestCase):
    """(a) docs/cli.md against the program's --help."""

    def test_every_option_of_every_subcommand_is_in_cli_md(self):
        cli_md = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
        main_help = run_help()
        commands = subcommands(main_help)
        self.assertGreaterEqual(len(commands), 8, f"too few subcommands found in --help: {commands}")
        missing = []
        # The program's own options, anywhere in cli.md.
        everywhere = set(OPTION.findall(" ".join(code_spans(cli_md))))
        main_options = options_in(main_help)
        self.assertIn("--version", main_options)
        missing += [f"radiosity {o}" for o in main_options if o not in everywhere]
        documented = sections(cli_md)
        total = len(main_options)
        for command in commands:
            options = options_in(run_help(command))
            total += len(options)
            section = next((body for heading, body in documented
                            if re.search(rf"`(radiosity )?{re.escape(command)}`", heading)), None)
            if section is None:
                missing.append(f"radiosity {command}: no '## ' section whose heading names `{command}`")
                continue
            in_section = set(OPTION.findall(" ".join(code_spans(section))))
            missing += [f"radiosity {command} {o}" for o in options if o not in in_section]
        self.assertGreaterEqual(total, 50, "too few options found in the --help texts")
        self.assertEqual(missing, [], "options the program has that docs/cli.md does not document")


class JobSpecKeys(unittest.TestCase):
    """(b) docs/job-spec.md against the sources that read a job spec."""

    @staticmethod
    def sources():
        files = []
        for folder in ("jobs", "engine"):
            files += sorted((ROOT / folder).rglob("*.cpp")) + sorted((ROOT / folder).rglob("*.h"))
        return {f: f.read_text(encoding="utf-8", errors="replace") for f in files}

    def accepted_keys(self):
        sources = self.sources()
        found = {}  # kind of name -> set

        def add(kind, names):
            found.setdefault(kind, set()).update(names)

        for path, text in sources.items():
            # The component registry: numeric options, component kinds, names, parameters.
            add("numeric option", re.findall(r'NumberRule\{\s*"([a-z0-9_]+)"', text))
            add("component kind", re.findall(r'kindOf<[^>]*>\(\s*"([a-z0-9_]+)"\s*\)', text))
            add("component name", re.findall(r'Named<\w+>\{\s*"([a-z0-9_]+)"', text))
            for parameter, option in re.findall(r'ComponentParameter\{\s*"([a-z0-9_]+)"\s*,\s*"([a-z0-9_]+)"\s*\}', text):
                add("component parameter", [parameter])
                add("numeric option", [option])
            # Every "unknown key (valid: a, b, c)" message a reader gives lists the keys it takes.
            for listed in re.findall(r'unknown key \(valid: ([a-z0-9_, ]+)\)', text):
                add("nested or region key", [k.strip() for k in listed.split(",") if k.strip()])
            # The spec reader: keys compared with string literals.
            if "SpecReader" in text:
                add("spec key", re.findall(r'\bkey\s*[!=]=\s*"([a-z0-9_]+)"', text))
                for block in re.findall(r'for \(const auto key : \{([^}]*)\}\)', text):
                    add("spec key", re.findall(r'"([a-z0-9_]+)"', block))
        return found

    def test_the_extraction_finds_the_keys(self):
        found = self.accepted_keys()
        least = {"numeric option": 15, "component kind": 6, "component name": 15,
                 "component parameter": 8, "spec key": 6, "nested or region key": 6}
        for kind, n in least.items():
            self.assertGreaterEqual(len(found.get(kind, ())), n,
                                    f"found only {sorted(found.get(kind, ()))} as {kind}s: the sources' shape changed")
        # A few that any reader of a job spec must have: the extraction is looking in the right place.
        every = set().union(*found.values())
        for key in ("version", "basis", "residual", "points", "limits", "wall_s", "tolerance", "haar", "shooting"):
            self.assertIn(key, every)

    def test_every_key_is_in_job_spec_md(self):
        spans = code_spans((ROOT / "docs" / "job-spec.md").read_text(encoding="utf-8"))
        words = set()
        for span in spans:
            words.update(re.findall(r"[A-Za-z0-9_]+", span))
        missing = []
        for kind, names in sorted(self.accepted_keys().items()):
            missing += [f"{kind} '{name}'" for name in sorted(names) if name not in words]
        self.assertEqual(missing, [], "keys the job-spec reader accepts that docs/job-spec.md does not document")


class ReadmeAndLinks(unittest.TestCase):
    """(c) the README's length and every relative link of the README and docs/."""

    def test_readme_is_a_front_page(self):
        lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
        self.assertLessEqual(len(lines), README_MAX_LINES, f"README.md has {len(lines)} lines")

    def documents(self):
        docs = sorted((ROOT / "docs").rglob("*.md"))
        self.assertGreaterEqual(len(docs), 6, "docs/ has too few Markdown files")
        return [ROOT / "README.md"] + docs

    def test_every_relative_link_resolves(self):
        broken, pending, checked = [], [], 0
        for doc in self.documents():
            text = re.sub(r"`[^`\n]*`", "", without_code_blocks(doc.read_text(encoding="utf-8")))
            targets = re.findall(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)", text)
            targets += re.findall(r"(?m)^\s*\[[^\]]+\]:\s*(\S+)", text)
            for target in targets:
                if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # http:, https:, mailto:
                    continue
                checked += 1
                path, _, fragment = target.partition("#")
                where = f"{doc.relative_to(ROOT)}: {target}"
                file = doc if not path else (doc.parent / path).resolve()
                try:
                    relative = file.relative_to(ROOT.resolve()).as_posix()
                except ValueError:
                    broken.append(where + " (outside the repository)")
                    continue
                if not file.exists():
                    (pending if relative in PENDING_DOCUMENTS else broken).append(where)
                    continue
                if fragment and file.suffix == ".md" and fragment not in anchors(file.read_text(encoding="utf-8")):
                    broken.append(where + " (no such heading)")
        self.assertGreater(checked, 20, "too few relative links found")
        for where in pending:
            print(f"docs_test: note: {where}: not written yet (PENDING_DOCUMENTS)", file=sys.stderr)
        self.assertEqual(broken, [], "relative links that lead nowhere")


def main():
    global PROGRAM, ROOT
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    PROGRAM = str(pathlib.Path(sys.argv[1]).resolve())
    ROOT = pathlib.Path(sys.argv[2]).resolve()
    result = unittest.main(argv=[sys.argv[0], "-v"], exit=False).result
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
