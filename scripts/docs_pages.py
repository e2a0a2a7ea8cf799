"""The pages the docs checks read: every .md under the docs folder, then the
README beside it (shared by docs_samples.py and docs_commands.py)."""
import os


def pages(docs_dir):
    found = sorted(os.path.join(d, f) for d, _, fs in os.walk(docs_dir) for f in fs if f.endswith(".md"))
    readme = os.path.join(os.path.dirname(os.path.abspath(docs_dir)), "README.md")
    if os.path.exists(readme):
        found.append(readme)
    return found
