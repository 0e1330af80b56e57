"""Drop-in replacements for other graph-cut packages' Python APIs.

    from gcut.compat import gco        # instead of `import gco`     (gco-wrapper)
    from gcut.compat import maxflow    # instead of `import maxflow` (PyMaxflow)
"""
