// The plan form: wind table rows add/remove, unit labels that follow the unit choices, and
// only the parachute fields of the chosen way. Without JavaScript every field still shows
// and the form still submits; nothing here is needed for a correct answer.
(function () {
  "use strict";
  var form = document.getElementById("plan-form");
  if (!form) return;

  // Wind table rows
  var body = document.getElementById("wind-rows");
  var template = document.getElementById("wind-row-template");
  var addButton = document.getElementById("add-wind-row");

  function nextRow() {
    var max = -1;
    body.querySelectorAll("tr[data-row]").forEach(function (tr) {
      max = Math.max(max, parseInt(tr.getAttribute("data-row"), 10));
    });
    return max + 1;
  }

  function showRemoveButtons() {
    var rows = body.querySelectorAll("tr[data-row]");
    rows.forEach(function (tr) {
      var button = tr.querySelector(".js-remove-row");
      if (button) button.hidden = rows.length <= 1;
    });
  }

  if (body && template && addButton) {
    addButton.hidden = false;
    addButton.addEventListener("click", function () {
      var row = String(nextRow());
      var html = template.innerHTML.split("__ROW__").join(row);
      body.insertAdjacentHTML("beforeend", html);
      showRemoveButtons();
      var inputs = body.querySelectorAll('tr[data-row="' + row + '"] input');
      if (inputs.length) inputs[0].focus();
    });
    body.addEventListener("click", function (event) {
      var target = event.target;
      if (target && target.classList && target.classList.contains("js-remove-row")) {
        var tr = target.closest("tr");
        if (tr && body.querySelectorAll("tr[data-row]").length > 1) tr.remove();
        showRemoveButtons();
      }
    });
    showRemoveButtons();
  }

  // Unit labels follow the unit choices (the choice says which unit the numbers are in).
  var speedLabels = { kt: "kt", mph: "mph", ms: "m/s", kmh: "km/h" };
  function follow(selectId, labelClass, render) {
    var select = document.getElementById(selectId);
    if (!select) return;
    var update = function () {
      document.querySelectorAll(labelClass).forEach(function (el) {
        el.textContent = "(" + render(select.value) + ")";
      });
    };
    select.addEventListener("change", update);
    update();
  }
  follow("f-wind_speed_unit", ".js-speed-unit", function (v) { return speedLabels[v] || v; });
  follow("f-wind_altitude_unit", ".js-alt-unit", function (v) { return v + " AMSL"; });
  follow("f-rocket_mass_unit", ".js-mass-unit", function (v) { return v; });
  follow("f-geometry_length_unit", ".js-shape-unit", function (v) { return v; });

  // The footer's unit switch on this page: the typed form goes to the server with the
  // other system (the "Show the form in ..." button) and comes back with every number
  // converted, instead of the switch's reload of the example (which would drop them).
  var unitsLink = document.getElementById("units-link");
  var unitsButton = document.getElementById("form-units-switch");
  if (unitsLink && unitsButton) {
    unitsLink.addEventListener("click", function (event) {
      event.preventDefault();
      unitsButton.click();
    });
  }

  // Parachutes: show the fields of the chosen way only.
  document.querySelectorAll(".chute").forEach(function (box) {
    var select = box.querySelector(".js-chute-way");
    if (!select) return;
    var update = function () {
      box.querySelectorAll(".way").forEach(function (div) {
        div.hidden = !div.classList.contains("way-" + select.value);
      });
    };
    select.addEventListener("change", update);
    update();
  });
})();
