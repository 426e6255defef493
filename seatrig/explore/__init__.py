"""`seatrig explore`: the design studio in the browser (a Bokeh server application).

One concept per module:

- `models`: what differs by seat model (`--model horizontal|vertical`): the sliders beside the
  design's, the numbers, the curves' laws and the labels (`page_model`);
- `study`: a `seatrig pareto` folder read back (named points, front, nominal seat);
- `live`: what one design shows (`SeatView`) and the worker that simulates the newest
  slider position off the event loop;
- `search`: `seatrig optimize` started from the page, with progress and a cancel;
- `readout`: the page's text: the numbers with their stable element ids, the pinned
  designs' table, the design as a parameters file, the opening design from the address;
- `figures`: the plots and their data sources;
- `app`: the page (one Bokeh document per session); `server`: serving it.

Bokeh is an optional dependency (`pip install "seatrig[explore]"`): importing this package
imports none of it; `app`, `figures` and `server` need it.
"""
