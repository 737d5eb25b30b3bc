"""The main job's report: every experiment's records and figures as text, HTML and a folder.

* :mod:`ilc.report.reproduce`: the job, ``ilc reproduce``: runs the registered experiments
  and writes the report folder;
* :mod:`ilc.report.sections`: the sections, one per registered experiment
  (:mod:`ilc.experiments.registry`), with their records, figures and captions;
* :mod:`ilc.report.report`: the headline, the Markdown report and ``results.json``;
* :mod:`ilc.report.html`: the self-contained HTML page;
* :mod:`ilc.report.folder`: which folders may be replaced, the marker, the lock.

Nothing here lists the experiments: a new section is one module in :mod:`ilc.experiments`.
"""
