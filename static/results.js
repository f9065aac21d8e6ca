// The results page: draw each figure from the JSON embedded in the page (no request other
// than plotly.min.js from this server), and lay the plots out for A4 when printing.
(function () {
  "use strict";
  var holder = document.getElementById("figures-data");
  if (!holder || typeof Plotly === "undefined") return;
  var figures = JSON.parse(holder.textContent);
  var drawn = [];

  document.querySelectorAll("[data-figure]").forEach(function (el) {
    var fig = figures[el.getAttribute("data-figure")];
    if (!fig) return;
    Plotly.newPlot(el, fig.data, fig.layout, fig.config).then(function () {
      el.setAttribute("data-rendered", "true");
    });
    drawn.push(el);
  });

  // Print: draw at the A4 width of the print stylesheet, then give the screen size back.
  var printWidth = 680;
  function forPrint() {
    drawn.forEach(function (el) {
      var tall = el.classList.contains("zones");
      Plotly.relayout(el, { width: printWidth, height: tall ? 600 : 400 });
    });
  }
  function forScreen() {
    drawn.forEach(function (el) {
      Plotly.relayout(el, { width: null, height: null, autosize: true });
    });
  }
  window.addEventListener("beforeprint", forPrint);
  window.addEventListener("afterprint", forScreen);

  document.querySelectorAll(".js-print").forEach(function (button) {
    button.hidden = false;
    button.addEventListener("click", function () { window.print(); });
  });
})();
