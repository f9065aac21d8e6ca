// A job page (the season, the offline map): poll the job (GET /api/v1/jobs/{id}) and move
// its progress bar; reload the page when the job ends, so the server shows the result.
// The page's box carries data-job-id, data-state and data-job-noun ("hours", "tiles"),
// and data-job-grouped when its counts are written with thousands separators; inside it
// the state ([data-job-state]), the count ([data-job-count]) and the <progress> bar.
(function () {
  "use strict";
  var box = document.querySelector("[data-job-id]");
  if (!box) return;
  var state = box.getAttribute("data-state");
  if (state !== "queued" && state !== "running") return;
  var id = box.getAttribute("data-job-id");
  var noun = box.getAttribute("data-job-noun");
  var grouped = box.hasAttribute("data-job-grouped");
  var bar = box.querySelector("progress");
  var count = box.querySelector("[data-job-count]");
  var label = box.querySelector("[data-job-state]");
  function number(n) { return grouped ? n.toLocaleString("en") : String(n); }
  function poll() {
    fetch("/api/v1/jobs/" + encodeURIComponent(id), { headers: { Accept: "application/json" } })
      .then(function (r) { return r.json(); })
      .then(function (job) {
        bar.max = job.hours_total;
        bar.value = job.hours_done;
        label.textContent = job.state;
        var left = job.seconds_left === null ? "" : ", about " + Math.round(job.seconds_left) + " s left";
        count.textContent = number(job.hours_done) + " of " + number(job.hours_total) + " " + noun + left;
        if (job.state === "queued" || job.state === "running") {
          window.setTimeout(poll, 1000);
        } else {
          window.location.reload();
        }
      })
      .catch(function () { window.setTimeout(poll, 3000); });
  }
  window.setTimeout(poll, 500);
})();
