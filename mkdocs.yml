# The documentation: `mkdocs build --strict` (tests/test_docs.py builds it and fails on a
# broken link or anchor).
site_name: nf15b-harness
docs_dir: docs
strict: true
nav:
  - Home: index.md
  - User guide: guide.md
  - Test cards: cards.md
  - The shipped cards, flown: shipped-cards.md
  - The aircraft model: aircraft.md
  - The model against independent data: model.md
  - Results: results.md
  - Linear analysis and handling qualities: analysis.md
  - Margins of an adaptive law: margins.md
  - Your own control law: own-law.md
  - The benchmark: benchmark.md
  - Benchmark results: benchmark-results.md
  - MAVLink and ground stations: mavlink.md
  - MAVLink parameters and peers: mavlink-parameters.md
  - Speed: speed.md
  - Soak tests: soak.md
  - Tests: testing.md
  - Reliability: reliability.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  links:
    not_found: warn
    anchors: warn
