#!/usr/bin/env python3
"""Fails if the built book has a broken internal link or image, or a formula KaTeX did not render.

Usage: check_links.py BOOK_HTML_DIR
"""
import html.parser
import os
import sys
import urllib.parse


class Collect(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for key in ("href", "src"):
            if key in a and a[key]:
                self.refs.append(a[key])


def main(root):
    pages, errors = {}, []
    for d, _, files in os.walk(root):
        for f in files:
            # mdbook's 404 page links to the site root by design.
            if f.endswith(".html") and f != "404.html":
                path = os.path.join(d, f)
                c = Collect()
                text = open(path, encoding="utf-8").read()
                c.feed(text)
                pages[os.path.normpath(path)] = (c, text)
    for path, (c, text) in pages.items():
        if "katex-error" in text:
            errors.append(f"{path}: a formula failed to render (katex-error)")
        for ref in c.refs:
            u = urllib.parse.urlparse(ref)
            if u.scheme or ref.startswith("//") or ref.startswith("mailto:"):
                continue
            target = os.path.normpath(os.path.join(os.path.dirname(path), urllib.parse.unquote(u.path))) if u.path else path
            if os.path.isdir(target):
                target = os.path.join(target, "index.html")
            if not os.path.exists(target):
                errors.append(f"{path}: broken link {ref}")
            elif u.fragment and target in pages and u.fragment not in pages[target][0].ids:
                errors.append(f"{path}: missing anchor {ref}")
    for e in errors:
        print(e)
    print(f"checked {len(pages)} pages: {len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
