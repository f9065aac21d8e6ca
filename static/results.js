// The results page: draw each figure from the JSON embedded in the page (no request other
// than plotly.min.js from this server), and lay the plots out for A4 when printing.
(function () {
  "use strict";
  var holder = document.getElementById("figures-data");
  if (!holder || typeof Plotly === "undefined") return;
  var figures = JSON.parse(holder.textContent);
  var drawn = [];
  var pending = [];

  document.querySelectorAll("[data-figure]").forEach(function (el) {
    var fig = figures[el.getAttribute("data-figure")];
    if (!fig) return;
    pending.push(Plotly.newPlot(el, fig.data, fig.layout, fig.config).then(function () {
      el.setAttribute("data-rendered", "true");
    }));
    drawn.push(el);
  });
  // When every plot is drawn, in ms from the start of the navigation (benchmarks/pages.py).
  Promise.all(pending).then(function () {
    document.documentElement.setAttribute("data-plots-drawn-ms", String(Math.round(performance.now())));
  });

  // Print: draw at the A4 width of the print stylesheet, then give the screen size back.
  // 88 mm x 75 mm (92 mm for the zones) at 96 px per inch, as in print.css.
  var printWidth = 330;
  function forPrint() {
    drawn.forEach(function (el) {
      var tall = el.classList.contains("zones");
      var update = {
        width: printWidth, height: tall ? 345 : 280, "font.size": 10, "title.font.size": 12
      };
      if (el.id === "plot-zones") {
        update.width = 675;
        update.height = 375;
        update.legend = {
          orientation: "v", x: 1.02, y: 1, xanchor: "left", yanchor: "top", yref: "paper"
        };
        update["margin.b"] = 50;
      }
      Plotly.relayout(el, update);
    });
  }
  function forScreen() {
    drawn.forEach(function (el) {
      var fig = figures[el.getAttribute("data-figure")];
      Plotly.relayout(el, {
        width: null, height: null, autosize: true,
        "font.size": fig.layout.font.size, "title.font.size": fig.layout.title.font.size,
        legend: fig.layout.legend, "margin.b": fig.layout.margin.b
      });
    });
  }
  window.addEventListener("beforeprint", forPrint);
  window.addEventListener("afterprint", forScreen);

  document.querySelectorAll(".js-print").forEach(function (button) {
    button.hidden = false;
    button.addEventListener("click", function () { window.print(); });
  });
})();
